"""Running the scripted expert: one episode, and success rates over seeds (tests, demo, benchmark)."""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np


@dataclass
class Episode:
    outcome: str
    info: dict
    steps: int
    frames: list[np.ndarray] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)


def run_expert_episode(env: gym.Env, seed: int, options: dict | None = None, keep_frames: bool = False) -> Episode:
    """Reset with `seed` and follow `expert_action()` until the episode ends."""
    obs, info = env.reset(seed=seed, options=options)
    base = env.unwrapped
    ep = Episode(outcome=info["outcome"], info=info, steps=0)
    if keep_frames:
        ep.frames.append(base.render())
    ep.states.append(obs["agent_pos"])
    while True:
        action = base.expert_action()
        obs, _, terminated, truncated, info = env.step(action)
        ep.actions.append(action)
        ep.states.append(obs["agent_pos"])
        ep.steps += 1
        if keep_frames:
            ep.frames.append(base.render())
        if terminated or truncated:
            break
    ep.outcome, ep.info = info["outcome"], info
    return ep


def expert_outcomes(env: gym.Env, seeds: range | list[int]) -> Counter:
    """Outcome counts of the expert over `seeds` (each seed picks condition seed % n)."""
    return Counter(run_expert_episode(env, s).outcome for s in seeds)

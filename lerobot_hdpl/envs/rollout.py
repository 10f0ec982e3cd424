"""Running the scripted expert: one episode, and success rates over seeds (tests, demo, benchmark)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np

from lerobot_hdpl.envs.expert import CommandNoise


@dataclass
class Episode:
    outcome: str
    info: dict
    steps: int
    frames: list[np.ndarray] = field(default_factory=list)
    states: list[np.ndarray] = field(default_factory=list)
    actions: list[np.ndarray] = field(default_factory=list)
    heights: list[np.ndarray] = field(default_factory=list)
    """`BoxLiftEnv.heights` (left hand, right hand, box) at each observation."""


def run_expert_episode(env: gym.Env, seed: int, options: dict | None = None, keep_frames: bool = False,
                       jitter_std: float = 0.0, command_noise: float = 0.0,
                       on_step: Callable[[gym.Env], None] | None = None) -> Episode:
    """Reset with `seed` and follow `expert_action()` until the episode ends.

    `jitter_std` > 0 adds independent Gaussian noise of that std (the action's units: metres for
    TOMM, radians for AIREC) to every command, drawn from `seed`: how much step-to-step jitter,
    the kind a learned policy adds, the task tolerates. `command_noise` > 0 adds the slowly wandering
    `expert.CommandNoise` of that std, drawn as `lerobot-hdpl collect --command-noise` draws it; the
    episode's `actions` are then the clean commands, as that recording stores them. `on_step(unwrapped
    env)` is called before each command is sent (a disturbance, e.g. experiments.disturbance.SidePush).
    With the env's `squeeze_overpress_m` its over-presses are added to the command sent, not to `actions`."""
    obs, info = env.reset(seed=seed, options=options)
    base = env.unwrapped
    noise_rng = np.random.default_rng(seed)
    wander = CommandNoise.for_episode(command_noise, base.action_space.shape[0], seed)
    ep = Episode(outcome=info["outcome"], info=info, steps=0)
    if keep_frames:
        ep.frames.append(base.render())
    ep.states.append(obs["agent_pos"])
    ep.heights.append(base.heights)
    while True:
        if on_step is not None:
            on_step(base)
        action = base.expert_action()
        if jitter_std > 0:
            action = (action + noise_rng.normal(0.0, jitter_std, action.shape)).astype(action.dtype)
        sent = action if wander is None else wander(action)
        if base.squeeze_overpress_m:  # sent only, as collect sends it: `actions` keep the regulator's
            sent = sent + base.expert_overpress()
        obs, _, terminated, truncated, info = env.step(sent)
        ep.actions.append(action)
        ep.states.append(obs["agent_pos"])
        ep.heights.append(base.heights)
        ep.steps += 1
        if keep_frames:
            ep.frames.append(base.render())
        if terminated or truncated:
            break
    ep.outcome, ep.info = info["outcome"], info
    return ep


def expert_outcomes(env: gym.Env, seeds: range | list[int], jitter_std: float = 0.0,
                    command_noise: float = 0.0) -> Counter:
    """Outcome counts of the expert over `seeds` (each seed picks condition seed % n)."""
    return Counter(run_expert_episode(env, s, jitter_std=jitter_std, command_noise=command_noise).outcome
                   for s in seeds)


def main(argv: list[str] | None = None) -> int:
    """`python -m lerobot_hdpl.envs.rollout --robot tomm --task box_22cm --seeds 20`: expert outcomes.

    Takes `lerobot-hdpl collect`'s demonstrator flags (`--guarded-close`, `--squeeze-depth-mm`,
    `--placement-jitter-mm`, ...), so a recipe's demonstrator is checked as it records."""
    import argparse

    # collect's table of demonstrator flags is the one home of their names, helps and defaults
    from lerobot_hdpl.datasets.collect import DEMONSTRATION_FLAGS, demonstrator_env_kwargs
    from lerobot_hdpl.envs.registry import ENVS, conditions

    parser = argparse.ArgumentParser(description="Outcome counts of the scripted expert per condition set.")
    parser.add_argument("--robot", default="tomm", choices=sorted(ENVS))
    parser.add_argument("--task", action="append", help="task name(s); default: every task of the robot but `taught`")
    parser.add_argument("--seeds", type=int, default=20, help="episodes per task (seeds 0..N-1 cycle its conditions)")
    parser.add_argument("--jitter-std", type=float, default=0.0,
                        help="std of independent Gaussian noise added to every expert command, step by step: jitter "
                             "such as a learned policy's (m for TOMM, rad for AIREC)")
    for flag, keywords in DEMONSTRATION_FLAGS.items():
        if flag == "--demos-per-condition":  # the protocol's episode count; here --seeds says how many
            continue
        if flag == "--command-noise":  # collect's help speaks of recording; here nothing is recorded
            keywords = {**keywords, "help": "DART: send the expert's commands with this much slowly wandering "
                                            "noise (expert.CommandNoise, drawn as collect draws it; rad for "
                                            "AIREC, m for TOMM; default 0: none)"}
        parser.add_argument(flag, **keywords)
    args = parser.parse_args(argv)
    cls = ENVS[args.robot]
    try:
        settings = demonstrator_env_kwargs(vars(args))
    except ValueError as exc:
        parser.error(str(exc))
    tasks = args.task or [t for t in cls.robot_cls.conditions if t != "taught"]
    for task in tasks:
        try:
            env = cls(task=task, **settings)
        except ValueError as exc:  # a setting the robot's demonstrator has not, or a value the env refuses
            parser.error(str(exc))
        counts = expert_outcomes(env, range(args.seeds), jitter_std=args.jitter_std,
                                 command_noise=args.command_noise)
        env.close()
        n = sum(counts.values())
        names = ", ".join(f"{o} {counts.get(o, 0)}" for o in cls.robot_cls.outcome_names)
        print(f"{args.robot} {task:12s} ({len(conditions(args.robot, task))} conditions, {n} seeds): {names}; "
              f"success {100.0 * counts.get('success', 0) / n:.0f}%")
    return 0


if __name__ == "__main__":
    import lerobot_hdpl  # noqa: F401  (headless GL choice before mujoco renders)

    raise SystemExit(main())

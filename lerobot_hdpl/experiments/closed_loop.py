"""A trained checkpoint run in closed loop in the sim, in-process, as `lerobot-eval` runs it.

LeRobot's observation conversion and the checkpoint's own pre/post processors, one episode at a
time. `lerobot-hdpl figures` reads the policy's internal states along the episode and the
comparison times its control steps; neither is something a LeRobot command exposes.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from lerobot_hdpl.envs.configs import AirecEnv, TommEnv

# The ids the env types `tomm` / `airec` make, stated once in their configs.
GYM_IDS = {"tomm": TommEnv.GYM_ID, "airec": AirecEnv.GYM_ID}

StepHook = Callable[[dict, dict, float, gym.Env], None]
"""Called after each control step's action is computed, before it is sent, with (env observation,
pre-processed batch, seconds the step took, the unwrapped env: privileged state such as hand heights)."""

CommandFilter = Callable[[np.ndarray, dict, int], np.ndarray]
"""Called with (the policy's command, the env observation it came from, the control step); returns
the command to send instead: a disturbance of the commands, such as experiments.hand_hold.HandHold."""


def add_filter_weight_arguments(parser, runs: str = "--policy") -> None:
    """`--measured-input-weight` and its kin (the SARNN input filter, `FILTER_WEIGHT_FIELDS`) for a
    command that runs a checkpoint in-process, so that it runs it as lerobot-eval's Table II did."""
    from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import FILTER_WEIGHT_FIELDS

    for field in FILTER_WEIGHT_FIELDS:
        parser.add_argument(f"--{field.replace('_', '-')}", type=float, default=None,
                            help=f"run {runs} with --policy.{field} set, as lerobot-eval would "
                                 "(default: the checkpoint's own)")


def filter_weight_overrides(args) -> dict[str, float]:
    """The filter weights `add_filter_weight_arguments` asked for, as config fields (for `load_policy`)."""
    from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import FILTER_WEIGHT_FIELDS

    return {field: getattr(args, field) for field in FILTER_WEIGHT_FIELDS if getattr(args, field, None) is not None}


def load_policy(path: Path, overrides: dict[str, object] | None = None, command: str | None = None):
    """A trained checkpoint and its processors, as lerobot-eval builds them; `overrides` are config
    fields set as `--policy.<field>=<value>` sets them (checked by the config, as there). With
    `command` (a `lerobot-hdpl` subcommand's name) an override the config refuses ends the command
    with that name and the config's reason instead of a traceback."""
    import dataclasses

    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    config = PreTrainedConfig.from_pretrained(path)
    if overrides:
        try:
            config = dataclasses.replace(config, **overrides)  # re-runs the config's own checks
        except ValueError as error:
            if command is None:
                raise
            raise SystemExit(f"lerobot-hdpl {command}: {error}") from None
    config.device = "cpu"
    policy = get_policy_class(config.type).from_pretrained(path, config=config)
    policy.eval()
    preprocessor, postprocessor = make_pre_post_processors(config, pretrained_path=str(path),
                                                           preprocessor_overrides={"device_processor": {"device": "cpu"}})
    return policy, preprocessor, postprocessor


@torch.no_grad()
def run_episode(policy, preprocessor, postprocessor, robot: str, task: str, seed: int,
                on_step: StepHook | None = None, warm_up: bool = False,
                command_filter: CommandFilter | None = None) -> tuple[dict, list[str]]:
    """One episode from `env.reset(seed)`; returns the env's last info and its state names.

    A control step is pre-processor, `select_action` and post-processor, the part a robot's loop
    waits for; `warm_up` makes one untimed call first (a freshly loaded model's first forward pays
    one-off allocation costs) and resets the policy after it. `command_filter`, outside the timed
    part, changes what is sent.
    """
    from lerobot.envs.utils import preprocess_observation

    env = gym.make(GYM_IDS[robot], task=task)
    try:
        obs, info = env.reset(seed=seed)
        if warm_up:
            policy.reset()
            postprocessor(policy.select_action(preprocessor(preprocess_observation(obs))))
        policy.reset()
        done, step = False, 0
        while not done:
            start = time.perf_counter()
            batch = preprocessor(preprocess_observation(obs))
            action = postprocessor(policy.select_action(batch))
            elapsed = time.perf_counter() - start
            if on_step is not None:
                on_step(obs, batch, elapsed, env.unwrapped)
            command = action[0].numpy()
            if command_filter is not None:
                command = command_filter(command, obs, step)
            obs, _, terminated, truncated, info = env.step(command)
            done, step = terminated or truncated, step + 1
        return info, list(env.unwrapped.state_names)
    finally:
        env.close()

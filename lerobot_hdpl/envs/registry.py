"""Which simulated robots exist, and their Gymnasium ids (registered when lerobot_hdpl.envs is imported)."""

from __future__ import annotations

import gymnasium as gym
from gymnasium.envs.registration import registry as gym_registry

from lerobot_hdpl.envs.box_lift import BoxLiftEnv
from lerobot_hdpl.envs.description import BoxCondition, SimRobot

ENVS: dict[str, type[BoxLiftEnv]] = {}
"""Robot name (`tomm`, `airec`) -> its BoxLiftEnv subclass."""


def register_env(env_cls: type[BoxLiftEnv]) -> None:
    """Make a robot's env known: `ENVS[name]` and its Gymnasium id (idempotent)."""
    robot = env_cls.robot_cls
    ENVS[robot.name] = env_cls
    if robot.gym_id not in gym_registry:
        gym.register(
            id=robot.gym_id,
            entry_point=f"{env_cls.__module__}:{env_cls.__qualname__}",
            max_episode_steps=robot.episode_steps,
        )


def robot_class(robot: str) -> type[SimRobot]:
    try:
        return ENVS[robot].robot_cls
    except KeyError:
        raise ValueError(f"unknown robot {robot!r}; available: {sorted(ENVS)}") from None


def conditions(robot: str, task: str) -> tuple[BoxCondition, ...]:
    """The conditions a task name covers for a robot, in the order `reset(seed)` cycles them."""
    cls = robot_class(robot)
    if task not in cls.conditions:
        raise ValueError(f"unknown {robot} task {task!r}; choose from {sorted(cls.conditions)}")
    return cls.conditions[task]

"""Config of the simulated TOMM as a LeRobot robot (wraps `lerobot_hdpl/TommBoxLift-v0`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig


@RobotConfig.register_subclass("tomm_sim")
@dataclass
class TommSimConfig(RobotConfig):
    """Simulated TOMM: two hands lifting a cardboard box, cameras `left`/`right` 64x64x3.

    Attributes:
        task: the env's condition name (`taught`, `box_26cm`, `box_32cm`, `box_22cm`).
        seed: seed of the first episode; episode k is reset with `seed + k`.
        auto_reset: start the next episode as soon as one ends (needed by `lerobot-record`,
            which only counts time); `lerobot-hdpl collect` resets explicitly.
        condition_index / repetition: pin every episode to one condition of `task` (empty:
            the env picks it from the seed). With `seed`, they reproduce a recorded episode,
            e.g. for `lerobot-replay` (the values are in a collect dataset's
            meta/hdpl_protocol.json).
        feature_suffix: appended to every motor/sensor feature name. Leave empty for recording
            (the dataset names of docs/architecture.md); `.pos` for `lerobot-rollout`, which in
            LeRobot 0.6.1 hands the policy only scalar features named `*.pos` / `*.vel`.
    """

    task: str = "taught"
    seed: int = 0
    auto_reset: bool = True
    condition_index: int | None = None
    repetition: int | None = None
    feature_suffix: str = ""

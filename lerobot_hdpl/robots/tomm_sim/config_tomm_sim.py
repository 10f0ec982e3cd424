"""Config of the simulated TOMM as a LeRobot robot (wraps `lerobot_hdpl/TommBoxLift-v0`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig

from lerobot_hdpl.robots.config_base import SimRobotConfig


@RobotConfig.register_subclass("tomm_sim")
@dataclass
class TommSimConfig(SimRobotConfig):
    """Simulated TOMM: two hands lifting a cardboard box; `task` is one of `taught`, `box_26cm`, `box_32cm`, `box_22cm`.

    Every field is described in `SimRobotConfig`.
    """

    task: str = "taught"

"""Config of the simulated AIREC as a LeRobot robot (wraps `lerobot_hdpl/AirecBoxLift-v0`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig

from lerobot_hdpl.robots.config_base import SimRobotConfig


@RobotConfig.register_subclass("airec_sim")
@dataclass
class AirecSimConfig(SimRobotConfig):
    """Simulated AIREC: two arms lifting one of four boxes; `task` is one of `taught`, `fabric`, `cardboard`, `blue`, `white`, `untrained`.

    Every field is described in `SimRobotConfig`.
    """

    task: str = "taught"

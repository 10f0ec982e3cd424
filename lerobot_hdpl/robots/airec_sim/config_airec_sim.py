"""Config of the simulated AIREC as a LeRobot robot (wraps `lerobot_hdpl/AirecBoxLift-v0`)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.robots import RobotConfig


@RobotConfig.register_subclass("airec_sim")
@dataclass
class AirecSimConfig(RobotConfig):
    """Simulated AIREC: two arms lifting one of four boxes, cameras `left`/`right` 64x64x3.

    Attributes:
        task: the env's condition name (`taught`, `fabric`, `cardboard`, `blue`, `white`, `untrained`).
        seed: seed of the first episode; episode k is reset with `seed + k`.
        auto_reset: start the next episode as soon as one ends (needed by `lerobot-record`,
            which only counts time); `lerobot-hdpl collect` resets explicitly.
    """

    task: str = "taught"
    seed: int = 0
    auto_reset: bool = True

"""Config of the scripted demonstrator as a LeRobot teleoperator (sims only)."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("bimanual_scripted")
@dataclass
class BimanualScriptedConfig(TeleoperatorConfig):
    """Drives a connected `tomm_sim` / `airec_sim` with the env's scripted expert.

    Attributes:
        robot_id: the `--robot.id` of the sim robot to drive; leave empty when only one sim
            robot is connected in the process (the usual `lerobot-record` case).
        family: `tomm` or `airec`, only to describe `action_features` before the robot is
            found; empty: taken from the robot.
    """

    robot_id: str | None = None
    family: str | None = None

    def __post_init__(self):
        if self.family not in (None, "tomm", "airec"):
            raise ValueError(f"family must be 'tomm' or 'airec', got {self.family!r}")

"""Config of the real AIREC robot (two 7-DoF arms, 6-DoF hands, fingertip force), via ROS 2."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from lerobot.robots import RobotConfig

from lerobot_hdpl.robots.config_base import RealRobotConfig


@RobotConfig.register_subclass("airec")
@dataclass
class AirecConfig(RealRobotConfig):
    """The real AIREC, same features as `airec_sim` (6 arm joints, 4+4 fingertip forces per side).

    Attributes:
        left_joint_state_topic / right_joint_state_topic: sensor_msgs/msg/JointState; the
            first 6 positions are the taught joints (radians), in `joint_1..6` order.
        left_joint_command_topic / right_joint_command_topic: 50 Hz joint position command,
            std_msgs/msg/Float64MultiArray of 6 values.
        left_fingertip_topic / right_fingertip_topic: std_msgs/msg/Float32MultiArray of 8
            values, index fingertip 1..4 then middle fingertip 1..4 (newtons).
        joint_min / joint_max: 6 joint limits (radians) applied to both arms; clamp targets.
        force_limit_n: any fingertip force above this stops all commands.
        head_camera_topic, crops, low_level_rate_hz, connect_timeout_s, feature_suffix: see
            `RealRobotConfig`.
    """

    left_joint_state_topic: str = "/airec/left_arm/joint_states"
    right_joint_state_topic: str = "/airec/right_arm/joint_states"
    left_joint_command_topic: str = "/airec/left_arm/position_command"
    right_joint_command_topic: str = "/airec/right_arm/position_command"
    left_fingertip_topic: str = "/airec/left_hand/fingertip_forces"
    right_fingertip_topic: str = "/airec/right_hand/fingertip_forces"
    head_camera_topic: str = "/airec/head_camera/image_raw"
    joint_min: list[float] = field(default_factory=lambda: [-math.pi] * 6)
    joint_max: list[float] = field(default_factory=lambda: [math.pi] * 6)
    force_limit_n: float = 15.0

    def __post_init__(self):
        super().__post_init__()
        self._check_limits("joint_min", "joint_max", 6, "6 joint limits")

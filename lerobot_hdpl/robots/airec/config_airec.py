"""Config of the real AIREC robot (two 7-DoF arms, 6-DoF hands, fingertip force), via ROS 2."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from lerobot.robots import RobotConfig


@RobotConfig.register_subclass("airec")
@dataclass
class AirecConfig(RobotConfig):
    """The real AIREC, same features as `airec_sim` (6 arm joints, 4+4 fingertip forces per side).

    Attributes:
        left_joint_state_topic / right_joint_state_topic: sensor_msgs/msg/JointState; the
            first 6 positions are the taught joints (radians), in `joint_1..6` order.
        left_joint_command_topic / right_joint_command_topic: 50 Hz joint position command,
            std_msgs/msg/Float64MultiArray of 6 values.
        left_fingertip_topic / right_fingertip_topic: std_msgs/msg/Float32MultiArray of 8
            values, index fingertip 1..4 then middle fingertip 1..4 (newtons).
        head_camera_topic: sensor_msgs/msg/Image, cropped to `left_crop` / `right_crop`
            ([x, y, w, h] pixels; empty: that half) and resized to 64x64.
        joint_min / joint_max: 6 joint limits (radians) applied to both arms; clamp targets.
        force_limit_n: any fingertip force above this stops all commands.
        low_level_rate_hz: rate of the Eq. 3 interpolated commands (paper: 50 Hz).
        connect_timeout_s: how long `connect()` waits for every topic's first message.
        feature_suffix: appended to every motor/sensor feature name. Leave empty for recording
            (the dataset names of docs/architecture.md); `.pos` for `lerobot-rollout`, which in
            LeRobot 0.6.1 hands the policy only scalar features named `*.pos` / `*.vel`.
    """

    left_joint_state_topic: str = "/airec/left_arm/joint_states"
    right_joint_state_topic: str = "/airec/right_arm/joint_states"
    left_joint_command_topic: str = "/airec/left_arm/position_command"
    right_joint_command_topic: str = "/airec/right_arm/position_command"
    left_fingertip_topic: str = "/airec/left_hand/fingertip_forces"
    right_fingertip_topic: str = "/airec/right_hand/fingertip_forces"
    head_camera_topic: str = "/airec/head_camera/image_raw"
    left_crop: list[int] | None = None
    right_crop: list[int] | None = None
    joint_min: list[float] = field(default_factory=lambda: [-math.pi] * 6)
    joint_max: list[float] = field(default_factory=lambda: [math.pi] * 6)
    force_limit_n: float = 15.0
    low_level_rate_hz: int = 50
    connect_timeout_s: float = 5.0
    feature_suffix: str = ""

    def __post_init__(self):
        super().__post_init__()
        for name in ("joint_min", "joint_max"):
            if len(getattr(self, name)) != 6:
                raise ValueError(f"{name} must list 6 joint limits, got {getattr(self, name)}")
        if any(lo > hi for lo, hi in zip(self.joint_min, self.joint_max, strict=True)):
            raise ValueError(f"joint_min {self.joint_min} must be <= joint_max {self.joint_max}")
        for name in ("left_crop", "right_crop"):
            crop = getattr(self, name)
            if crop is not None and len(crop) == 0:
                setattr(self, name, None)
            elif crop is not None and len(crop) != 4:
                raise ValueError(f"{name} must be [x, y, w, h], got {crop}")

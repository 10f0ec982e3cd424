"""Config of the real TOMM robot (two UR5 arms, Allegro hands, skin), reached through ROS 2."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.robots import RobotConfig

from lerobot_hdpl.robots.config_base import RealRobotConfig


@RobotConfig.register_subclass("tomm")
@dataclass
class TommConfig(RealRobotConfig):
    """The real TOMM, same features as `tomm_sim` (hand positions, skin force and proximity).

    Attributes:
        left_hand_pose_topic / right_hand_pose_topic: measured palm pose,
            geometry_msgs/msg/PoseStamped in the world frame (metres).
        left_hand_command_topic / right_hand_command_topic: 50 Hz palm position command,
            geometry_msgs/msg/PointStamped (metres).
        left_skin_topic / right_skin_topic: std_msgs/msg/Float32MultiArray [force N, proximity m].
        workspace_min / workspace_max: [x, y, z] box every hand target is clamped to; set
            them for your cell before the first run.
        force_limit_n: a skin force above this stops all commands (the paper's force error).
        head_camera_topic, crops, low_level_rate_hz, connect_timeout_s, feature_suffix: see
            `RealRobotConfig`.
    """

    left_hand_pose_topic: str = "/tomm/left_hand/pose"
    right_hand_pose_topic: str = "/tomm/right_hand/pose"
    left_hand_command_topic: str = "/tomm/left_hand/position_command"
    right_hand_command_topic: str = "/tomm/right_hand/position_command"
    left_skin_topic: str = "/tomm/left_hand/skin"
    right_skin_topic: str = "/tomm/right_hand/skin"
    head_camera_topic: str = "/tomm/head_camera/image_raw"
    workspace_min: list[float] = field(default_factory=lambda: [0.2, -0.6, 0.0])
    workspace_max: list[float] = field(default_factory=lambda: [0.9, 0.6, 0.6])
    force_limit_n: float = 20.0

    def __post_init__(self):
        super().__post_init__()
        self._check_limits("workspace_min", "workspace_max", 3, "[x, y, z]")

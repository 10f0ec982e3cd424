"""Config of the real TOMM robot (two UR5 arms, Allegro hands, skin), reached through ROS 2."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.robots import RobotConfig


@RobotConfig.register_subclass("tomm")
@dataclass
class TommConfig(RobotConfig):
    """The real TOMM, same features as `tomm_sim` (hand positions, skin force and proximity).

    Attributes:
        left_hand_pose_topic / right_hand_pose_topic: measured palm pose,
            geometry_msgs/msg/PoseStamped in the world frame (metres).
        left_hand_command_topic / right_hand_command_topic: 50 Hz palm position command,
            geometry_msgs/msg/PointStamped (metres).
        left_skin_topic / right_skin_topic: std_msgs/msg/Float32MultiArray [force N, proximity m].
        head_camera_topic: sensor_msgs/msg/Image (rgb8 or bgr8), cropped to `left_crop` /
            `right_crop` ([x, y, w, h] pixels; empty: that half) and resized to 64x64.
        workspace_min / workspace_max: [x, y, z] box every hand target is clamped to; set
            them for your cell before the first run.
        force_limit_n: a skin force above this stops all commands (the paper's force error).
        low_level_rate_hz: rate of the Eq. 3 interpolated commands (paper: 50 Hz).
        connect_timeout_s: how long `connect()` waits for every topic's first message.
        feature_suffix: appended to every motor/sensor feature name. Leave empty for recording
            (the dataset names of docs/architecture.md); `.pos` for `lerobot-rollout`, which in
            LeRobot 0.6.1 hands the policy only scalar features named `*.pos` / `*.vel`.
    """

    left_hand_pose_topic: str = "/tomm/left_hand/pose"
    right_hand_pose_topic: str = "/tomm/right_hand/pose"
    left_hand_command_topic: str = "/tomm/left_hand/position_command"
    right_hand_command_topic: str = "/tomm/right_hand/position_command"
    left_skin_topic: str = "/tomm/left_hand/skin"
    right_skin_topic: str = "/tomm/right_hand/skin"
    head_camera_topic: str = "/tomm/head_camera/image_raw"
    left_crop: list[int] | None = None
    right_crop: list[int] | None = None
    workspace_min: list[float] = field(default_factory=lambda: [0.2, -0.6, 0.0])
    workspace_max: list[float] = field(default_factory=lambda: [0.9, 0.6, 0.6])
    force_limit_n: float = 20.0
    low_level_rate_hz: int = 50
    connect_timeout_s: float = 5.0
    feature_suffix: str = ""

    def __post_init__(self):
        super().__post_init__()
        for name in ("workspace_min", "workspace_max"):
            if len(getattr(self, name)) != 3:
                raise ValueError(f"{name} must be [x, y, z], got {getattr(self, name)}")
        if any(lo > hi for lo, hi in zip(self.workspace_min, self.workspace_max, strict=True)):
            raise ValueError(f"workspace_min {self.workspace_min} must be <= workspace_max {self.workspace_max}")
        for name in ("left_crop", "right_crop"):
            crop = getattr(self, name)
            if crop is not None and len(crop) == 0:
                setattr(self, name, None)
            elif crop is not None and len(crop) != 4:
                raise ValueError(f"{name} must be [x, y, w, h], got {crop}")

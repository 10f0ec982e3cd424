"""Config of AIREC's remote lead-through device (paper section V-B), read over ROS 2."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("lead_through")
@dataclass
class LeadThroughConfig(TeleoperatorConfig):
    """The operator moves a leader device by hand; AIREC's arms follow its joint angles.

    Attributes:
        left_joint_state_topic / right_joint_state_topic: the device's sensor_msgs/msg/JointState;
            the first 6 positions map to AIREC's joint_1..6 of that side.
        joint_offsets: 12 radians added to the device angles (left then right) so that its zero
            pose matches AIREC's.
        connect_timeout_s: how long `connect()` waits for the device's first messages.
    """

    left_joint_state_topic: str = "/airec_leader/left/joint_states"
    right_joint_state_topic: str = "/airec_leader/right/joint_states"
    joint_offsets: list[float] = field(default_factory=lambda: [0.0] * 12)
    connect_timeout_s: float = 5.0

    def __post_init__(self):
        if len(self.joint_offsets) != 12:
            raise ValueError(f"joint_offsets must list 12 values (left then right), got {len(self.joint_offsets)}")

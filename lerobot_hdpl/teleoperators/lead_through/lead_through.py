"""`lead_through`: AIREC's lead-through teaching device over ROS 2 (rclpy imported lazily)."""

from __future__ import annotations

import numpy as np
from lerobot.teleoperators import Teleoperator
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import names
from lerobot_hdpl.robots.device_mixins import NoCalibrationMixin, NoFeedbackMixin
from lerobot_hdpl.teleoperators.lead_through.config_lead_through import LeadThroughConfig


class LeadThrough(NoCalibrationMixin, NoFeedbackMixin, Teleoperator):
    config_class = LeadThroughConfig
    name = "lead_through"

    def __init__(self, config: LeadThroughConfig):
        super().__init__(config)
        self.config = config
        self.bridge = None

    @property
    def action_features(self) -> dict:
        return names.action_features("airec")

    @property
    def is_connected(self) -> bool:
        return self.bridge is not None

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        from lerobot_hdpl.robots.ros2_bridge import Ros2Bridge, wait_or_shut_down

        joint_state = "sensor_msgs/msg/JointState"
        bridge = Ros2Bridge(
            "lerobot_hdpl_lead_through",
            subscriptions={
                "left": (self.config.left_joint_state_topic, joint_state),
                "right": (self.config.right_joint_state_topic, joint_state),
            },
            publishers={},
            device="The AIREC lead-through device (--teleop.type=lead_through)",
        )
        self.bridge = wait_or_shut_down(bridge, self.config.connect_timeout_s)

    @check_if_not_connected
    def get_action(self) -> dict:
        q = np.concatenate([np.asarray(self.bridge.get(side).position[:6], float) for side in ("left", "right")])
        q = q + np.asarray(self.config.joint_offsets, float)
        return {n: float(v) for n, v in zip(names.AIREC_ACTION_NAMES, q, strict=True)}

    @check_if_not_connected
    def disconnect(self) -> None:
        self.bridge.shutdown()
        self.bridge = None

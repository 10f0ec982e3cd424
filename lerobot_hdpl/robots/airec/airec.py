"""The real AIREC robot as a LeRobot Robot (ROS 2 bridge, Eq. 3 low-level loop, force stop)."""

from __future__ import annotations

import numpy as np

from lerobot_hdpl.robots.airec.config_airec import AirecConfig
from lerobot_hdpl.robots.real import RealBimanualRobot

JOINT_STATE = "sensor_msgs/msg/JointState"
FLOAT64S = "std_msgs/msg/Float64MultiArray"
FLOATS = "std_msgs/msg/Float32MultiArray"
IMAGE = "sensor_msgs/msg/Image"


class Airec(RealBimanualRobot):
    config_class = AirecConfig
    name = "airec"
    family = "airec"

    def _make_bridge(self):
        from lerobot_hdpl.robots.ros2_bridge import Ros2Bridge

        c = self.config
        return Ros2Bridge(
            "lerobot_hdpl_airec",
            subscriptions={
                "left_joints": (c.left_joint_state_topic, JOINT_STATE),
                "right_joints": (c.right_joint_state_topic, JOINT_STATE),
                "left_fingertips": (c.left_fingertip_topic, FLOATS),
                "right_fingertips": (c.right_fingertip_topic, FLOATS),
                "head_camera": (c.head_camera_topic, IMAGE),
            },
            publishers={
                "left_command": (c.left_joint_command_topic, FLOAT64S),
                "right_command": (c.right_joint_command_topic, FLOAT64S),
            },
            device="The real AIREC robot (--robot.type=airec)",
        )

    def _read_state(self) -> np.ndarray:
        values: list[float] = []
        for side in ("left", "right"):
            values += list(self.bridge.get(f"{side}_joints").position)[:6]
            values += list(self.bridge.get(f"{side}_fingertips").data)[:8]
        return np.asarray(values, dtype=np.float64)

    def _hand_forces(self, state: np.ndarray) -> np.ndarray:
        # a hand's force is its largest fingertip reading (index 1..4, middle 1..4)
        return np.asarray([state[6:14].max(), state[20:28].max()])

    def _limits(self):
        lo, hi = self.config.joint_min, self.config.joint_max
        return np.asarray(lo + lo), np.asarray(hi + hi)

    def _send_command(self, q: np.ndarray) -> None:
        for side, part in (("left", q[:6]), ("right", q[6:])):
            msg = self.bridge.message_classes[f"{side}_command"]()
            msg.data = [float(v) for v in part]
            self.bridge.publish(f"{side}_command", msg)

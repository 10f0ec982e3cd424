"""The real TOMM robot as a LeRobot Robot (ROS 2 bridge, Eq. 3 low-level loop, force stop)."""

from __future__ import annotations

import numpy as np

from lerobot_hdpl.robots.real import RealBimanualRobot
from lerobot_hdpl.robots.tomm.config_tomm import TommConfig

POSE = "geometry_msgs/msg/PoseStamped"
POINT = "geometry_msgs/msg/PointStamped"
FLOATS = "std_msgs/msg/Float32MultiArray"
IMAGE = "sensor_msgs/msg/Image"


class Tomm(RealBimanualRobot):
    config_class = TommConfig
    name = "tomm"
    family = "tomm"

    def _make_bridge(self):
        from lerobot_hdpl.robots.ros2_bridge import Ros2Bridge

        c = self.config
        return Ros2Bridge(
            "lerobot_hdpl_tomm",
            subscriptions={
                "left_pose": (c.left_hand_pose_topic, POSE),
                "right_pose": (c.right_hand_pose_topic, POSE),
                "left_skin": (c.left_skin_topic, FLOATS),
                "right_skin": (c.right_skin_topic, FLOATS),
                "head_camera": (c.head_camera_topic, IMAGE),
            },
            publishers={
                "left_command": (c.left_hand_command_topic, POINT),
                "right_command": (c.right_hand_command_topic, POINT),
            },
            device="The real TOMM robot (--robot.type=tomm)",
        )

    def _read_state(self) -> np.ndarray:
        values = []
        for side in ("left", "right"):
            p = self.bridge.get(f"{side}_pose").pose.position
            skin = list(self.bridge.get(f"{side}_skin").data)
            values += [p.x, p.y, p.z, skin[0], skin[1]]
        return np.asarray(values, dtype=np.float64)

    def _hand_forces(self, state: np.ndarray) -> np.ndarray:
        return state[[3, 8]]

    def _limits(self):
        lo, hi = self.config.workspace_min, self.config.workspace_max
        return np.asarray(lo + lo), np.asarray(hi + hi)

    def _send_command(self, q: np.ndarray) -> None:
        for side, part in (("left", q[:3]), ("right", q[3:])):
            msg = self.bridge.message_classes[f"{side}_command"]()
            msg.point.x, msg.point.y, msg.point.z = (float(v) for v in part)
            self.bridge.publish(f"{side}_command", msg)

"""A small ROS 2 bridge for the real robots (and the lead-through device), imported lazily.

`rclpy` and the message packages come from a ROS 2 installation (`source
/opt/ros/<distro>/setup.bash`), not from PyPI, so nothing here is imported until a real device
connects; without them `require_ros2()` raises an error that names what is missing and which
topics the device would use.
"""

from __future__ import annotations

import importlib
import threading
import time
from collections.abc import Callable
from typing import Any


class Ros2Unavailable(ImportError):
    """rclpy (or a message package) is missing."""


def require_ros2(device: str, topics: dict[str, str], message_types: list[str]) -> Any:
    """Import rclpy and the message modules, or raise a clear error for `device`."""
    listing = "\n".join(f"  {role}: {topic}" for role, topic in topics.items())
    try:
        rclpy = importlib.import_module("rclpy")
    except ImportError as exc:
        raise Ros2Unavailable(
            f"{device} needs ROS 2 (the Python package `rclpy`), which is not importable here ({exc}).\n"
            "Install ROS 2 (Humble or newer), `source /opt/ros/<distro>/setup.bash` in this shell, and run "
            "the robot's ROS 2 bridge so these topics exist:\n" + listing
        ) from exc
    missing = []
    for type_name in message_types:
        package = type_name.split("/")[0]
        try:
            importlib.import_module(f"{package}.msg")
        except ImportError:
            missing.append(package)
    if missing:
        raise Ros2Unavailable(
            f"{device}: ROS 2 message packages {sorted(set(missing))} are not importable; "
            "install them with your ROS 2 distribution (e.g. ros-<distro>-common-interfaces)."
        )
    return rclpy


def _msg_class(type_name: str):
    """'sensor_msgs/msg/JointState' -> the message class."""
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


class Ros2Bridge:
    """One node with subscriptions that keep the latest message per role, and publishers.

    Args:
        node_name: the ROS 2 node name.
        subscriptions: role -> (topic, message type such as 'sensor_msgs/msg/JointState').
        publishers: role -> (topic, message type).
    """

    def __init__(
        self,
        node_name: str,
        subscriptions: dict[str, tuple[str, str]],
        publishers: dict[str, tuple[str, str]],
        device: str | None = None,
    ):
        topics = {role: topic for role, (topic, _) in {**subscriptions, **publishers}.items()}
        types = [t for _, t in subscriptions.values()] + [t for _, t in publishers.values()]
        self._rclpy = require_ros2(device or node_name, topics, types)
        if not self._rclpy.ok():
            self._rclpy.init()
        self.node = self._rclpy.create_node(node_name)
        self.latest: dict[str, Any] = {}
        self._lock = threading.Lock()
        self.subscription_topics = {role: topic for role, (topic, _) in subscriptions.items()}
        for role, (topic, type_name) in subscriptions.items():
            self.node.create_subscription(_msg_class(type_name), topic, self._store(role), 10)
        self.publishers = {
            role: self.node.create_publisher(_msg_class(type_name), topic, 10)
            for role, (topic, type_name) in publishers.items()
        }
        self.message_classes = {role: _msg_class(t) for role, (_, t) in publishers.items()}
        self._spinning = True
        self._thread = threading.Thread(target=self._spin, name=f"{node_name}-spin", daemon=True)
        self._thread.start()

    def _store(self, role: str) -> Callable:
        def callback(msg):
            with self._lock:
                self.latest[role] = msg

        return callback

    def _spin(self) -> None:
        while self._spinning and self._rclpy.ok():
            self._rclpy.spin_once(self.node, timeout_sec=0.01)

    def wait_for_messages(self, timeout_s: float) -> None:
        """Block until every subscription has delivered a message, or raise naming the silent topics."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            with self._lock:
                if all(role in self.latest for role in self.subscription_topics):
                    return
            time.sleep(0.02)
        silent = {r: t for r, t in self.subscription_topics.items() if r not in self.latest}
        raise ConnectionError(
            f"no message within {timeout_s:.1f} s on: {silent}. Is the robot's ROS 2 bridge running "
            "and ROS_DOMAIN_ID the same in this shell?"
        )

    def get(self, role: str):
        with self._lock:
            return self.latest[role]

    def publish(self, role: str, msg) -> None:
        self.publishers[role].publish(msg)

    def shutdown(self) -> None:
        self._spinning = False
        self._thread.join(timeout=1.0)
        self.node.destroy_node()


def wait_or_shut_down(bridge: Ros2Bridge, timeout_s: float) -> Ros2Bridge:
    """`bridge` once every subscription has delivered a message; if one stays silent, the bridge is shut
    down (its spin thread stopped, its node destroyed) before the ConnectionError naming the topic is
    raised, so a failed connect leaves no node behind and the device still reads as not connected."""
    try:
        bridge.wait_for_messages(timeout_s)
    except Exception:
        bridge.shutdown()
        raise
    return bridge

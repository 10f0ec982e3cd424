"""What the real TOMM and AIREC robots share: features, the head-camera crops, the low-level loop.

A real robot subclass says which ROS 2 topics it reads and writes (its config), how to turn
their messages into the named state values, and how to publish one low-level command. The
10 Hz `send_action` only sets the target of `InterpolatingController`, whose 50 Hz thread
sends the Eq. 3 commands (low_level.py).
"""

from __future__ import annotations

import logging

import numpy as np
from lerobot.robots import Robot
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import names
from lerobot_hdpl.robots.device_mixins import BimanualFeaturesMixin, NoCalibrationMixin
from lerobot_hdpl.robots.low_level import InterpolatingController
from lerobot_hdpl.robots.ros2_bridge import wait_or_shut_down

logger = logging.getLogger(__name__)


def crop_and_resize(image: np.ndarray, box: list[int] | None, side: str, size: int = 64) -> np.ndarray:
    """Crop the head camera image to one side ([x, y, w, h]; None: that half) and resize to 64x64."""
    import cv2

    h, w = image.shape[:2]
    if box is None:
        x, y, bw, bh = (0, 0, w // 2, h) if side == "left" else (w // 2, 0, w - w // 2, h)
    else:
        x, y, bw, bh = box
    crop = image[y : y + bh, x : x + bw]
    if crop.size == 0:
        raise ValueError(f"{side} crop {box} is outside the {w}x{h} head camera image")
    return cv2.resize(crop, (size, size), interpolation=cv2.INTER_AREA).astype(np.uint8)


def image_from_ros(msg) -> np.ndarray:
    """sensor_msgs/Image (rgb8 or bgr8) -> uint8 (H, W, 3) RGB."""
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8).reshape(msg.height, msg.step)
    image = data[:, : msg.width * 3].reshape(msg.height, msg.width, 3)
    return image[..., ::-1].copy() if msg.encoding.lower() == "bgr8" else image.copy()


class RealBimanualRobot(BimanualFeaturesMixin, NoCalibrationMixin, Robot):
    """Base of `Tomm` and `Airec`. Subclasses set `family` and implement the `_bridge_*` hooks."""

    def __init__(self, config):
        super().__init__(config)
        self.config = config
        self.cameras: dict = {}  # the head camera arrives as a ROS 2 topic, not a LeRobot camera
        self.bridge = None
        self.controller: InterpolatingController | None = None
        self._init_features(config)

    @property
    def is_connected(self) -> bool:
        return self.bridge is not None

    # hooks ------------------------------------------------------------------------------
    def _make_bridge(self):
        raise NotImplementedError

    def _read_state(self) -> np.ndarray:
        raise NotImplementedError

    def _read_head_image(self) -> np.ndarray:
        return image_from_ros(self.bridge.get("head_camera"))

    def _send_command(self, q: np.ndarray) -> None:
        raise NotImplementedError

    def _hand_forces(self, state: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _limits(self) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError

    # Transport protocol for the controller ---------------------------------------------
    def send_command(self, q: np.ndarray) -> None:
        self._send_command(q)

    def read_hand_forces(self) -> np.ndarray:
        return self._hand_forces(self._read_state())

    # Robot API -------------------------------------------------------------------------
    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        # _make_bridge raises a clear error without ROS 2
        self.bridge = wait_or_shut_down(self._make_bridge(), self.config.connect_timeout_s)
        lower, upper = self._limits()
        self.controller = InterpolatingController(
            self, lower, upper, self.config.force_limit_n, rate_hz=self.config.low_level_rate_hz
        )
        state = self._read_state()
        self.controller.initialize(self._command_part(state))
        self.controller.start()
        logger.info("%s connected.", self)

    def _command_part(self, state: np.ndarray) -> np.ndarray:
        """The commanded quantities (action order) inside the state vector."""
        index = {n: i for i, n in enumerate(self.state_names)}
        return np.asarray([state[index[n]] for n in self.action_names])

    @check_if_not_connected
    def get_observation(self) -> dict:
        state = self._read_state()
        obs = {n: float(v) for n, v in zip(self.state_keys, state, strict=True)}
        image = self._read_head_image()
        obs["left"] = crop_and_resize(image, self.config.left_crop, "left")
        obs["right"] = crop_and_resize(image, self.config.right_crop, "right")
        return obs

    @check_if_not_connected
    def send_action(self, action: dict) -> dict:
        """Set the next 10 Hz target (clamped); raises ForceLimitExceeded after a force stop."""
        target = self.controller.set_target(names.action_to_array(action, self.action_names, self.feature_suffix))
        return {n: float(v) for n, v in zip(self.action_keys, target, strict=True)}

    def reset_force_stop(self) -> None:
        """Re-arm the controller after a force stop (refused while the force is still high)."""
        self.controller.clear_force_stop()

    @check_if_not_connected
    def disconnect(self) -> None:
        if self.controller is not None:
            self.controller.stop()
        self.bridge.shutdown()
        self.bridge = None
        logger.info("%s disconnected.", self)

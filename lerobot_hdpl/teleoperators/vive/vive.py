"""`vive`: HTC Vive controllers as TOMM's teaching device (optional `openvr`, lazily imported)."""

from __future__ import annotations

import numpy as np
from lerobot.teleoperators import Teleoperator
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import names
from lerobot_hdpl.robots.device_mixins import NoCalibrationMixin, NoFeedbackMixin
from lerobot_hdpl.teleoperators.vive.config_vive import ViveConfig

# SteamVR tracking frame (x right, y up, z toward the operator) -> robot world (x fwd, y left, z up)
STEAMVR_TO_ROBOT = np.array([[0.0, 0.0, -1.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def clutched_hand_target(hand_at_engage, controller_at_engage, controller_now, scale: float) -> np.ndarray:
    """Hand target = hand position when the trigger went down + scaled controller displacement."""
    delta = STEAMVR_TO_ROBOT @ (np.asarray(controller_now, float) - np.asarray(controller_at_engage, float))
    return np.asarray(hand_at_engage, float) + scale * delta


class Vive(NoCalibrationMixin, NoFeedbackMixin, Teleoperator):
    config_class = ViveConfig
    name = "vive"

    def __init__(self, config: ViveConfig):
        super().__init__(config)
        self.config = config
        self.vr = None
        self._openvr = None
        self.device_index: dict[str, int] = {}
        self.hand = {"left": np.asarray(config.left_home, float), "right": np.asarray(config.right_home, float)}
        self._engage: dict[str, tuple[np.ndarray, np.ndarray] | None] = {"left": None, "right": None}

    @property
    def action_features(self) -> dict:
        return names.action_features("tomm")

    @property
    def is_connected(self) -> bool:
        return self.vr is not None

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        try:
            import openvr
        except ImportError as exc:
            raise ImportError(
                "The vive teleoperator needs the `openvr` package and SteamVR: "
                "pip install 'lerobot_policy_hdpl[vive]' (or pip install openvr), then start SteamVR "
                "with both controllers on."
            ) from exc
        try:
            vr = openvr.init(openvr.VRApplication_Other)
        except Exception as exc:  # openvr.OpenVRError: SteamVR not running, no headset, ...
            raise ConnectionError(f"SteamVR did not start a session ({exc}); is SteamVR running?") from exc
        controllers = [
            i for i in range(openvr.k_unMaxTrackedDeviceCount)
            if vr.getTrackedDeviceClass(i) == openvr.TrackedDeviceClass_Controller
        ]
        serial = {
            i: vr.getStringTrackedDeviceProperty(i, openvr.Prop_SerialNumber_String) for i in controllers
        }
        wanted = {"left": self.config.left_controller_serial, "right": self.config.right_controller_serial}
        for side, s in wanted.items():
            if s:
                match = [i for i, v in serial.items() if v == s]
                if not match:
                    openvr.shutdown()
                    raise ConnectionError(f"{side} controller {s} not found; SteamVR sees {sorted(serial.values())}")
                self.device_index[side] = match[0]
        rest = [i for i in controllers if i not in self.device_index.values()]
        for side in ("left", "right"):
            if side not in self.device_index:
                if not rest:
                    openvr.shutdown()
                    raise ConnectionError(f"two Vive controllers are needed; SteamVR sees {len(controllers)}")
                self.device_index[side] = rest.pop(0)
        self._openvr, self.vr = openvr, vr

    def _read(self, side: str) -> tuple[np.ndarray, float]:
        openvr = self._openvr
        index = self.device_index[side]
        poses = self.vr.getDeviceToAbsoluteTrackingPose(openvr.TrackingUniverseStanding, 0, openvr.k_unMaxTrackedDeviceCount)
        m = poses[index].mDeviceToAbsoluteTracking
        position = np.array([m[0][3], m[1][3], m[2][3]])
        _, state = self.vr.getControllerState(index)
        return position, float(state.rAxis[1].x)  # axis 1 is the trigger on Vive wands

    @check_if_not_connected
    def get_action(self) -> dict:
        for side in ("left", "right"):
            position, trigger = self._read(side)
            if trigger >= self.config.trigger_threshold:
                if self._engage[side] is None:
                    self._engage[side] = (self.hand[side].copy(), position)
                hand0, ctrl0 = self._engage[side]
                self.hand[side] = clutched_hand_target(hand0, ctrl0, position, self.config.scale)
            else:
                self._engage[side] = None
        q = np.concatenate([self.hand["left"], self.hand["right"]])
        return {n: float(v) for n, v in zip(names.TOMM_ACTION_NAMES, q, strict=True)}

    @check_if_not_connected
    def disconnect(self) -> None:
        self._openvr.shutdown()
        self.vr = None

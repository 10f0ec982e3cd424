"""`bimanual_keyboard`: keyboard teleoperation of `tomm_sim` / `airec_sim`.

Behaves like LeRobot's keyboard teleoperators: a pynput listener records key presses and
releases, `get_action()` turns the keys held now into an action; without pynput (or where it
cannot capture: Wayland, headless) it falls back to terminal input, where every key press is
one step; with neither, `connect()` raises an error saying what to install or use instead.
The mapping from keys to targets is the pure function `apply_keys`, tested without a keyboard.
"""

from __future__ import annotations

import logging
import sys
from queue import Empty, Queue

import numpy as np
from lerobot.teleoperators import Teleoperator
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import sim_registry
from lerobot_hdpl.robots.device_mixins import NoCalibrationMixin, NoFeedbackMixin
from lerobot_hdpl.teleoperators.bimanual_keyboard.config_bimanual_keyboard import BimanualKeyboardConfig

logger = logging.getLogger(__name__)

SIDE_KEYS = {"1": ("left",), "2": ("right",), "3": ("left", "right")}
TOMM_AXIS_KEYS = {"w": (0, 1.0), "s": (0, -1.0), "a": (1, 1.0), "d": (1, -1.0), "i": (2, 1.0), "k": (2, -1.0)}
SQUEEZE_KEYS = {"g": 1.0, "h": -1.0}


class KeyboardState:
    """Which hands are selected and, for AIREC, which joint."""

    def __init__(self):
        self.sides: tuple[str, ...] = ("left", "right")
        self.joint = 0


def apply_keys(family: str, target: np.ndarray, keys: list[str], state: KeyboardState, config) -> np.ndarray:
    """New command vector (action order) after one step with `keys` pressed.

    TOMM: half = 3 hand coordinates per side; squeezing moves each selected hand along y
    toward the other one. AIREC: half = 6 joints; the arms' axes mirror each other (equal joint
    values give mirror-image poses), so squeezing lowers `squeeze_joint` (shoulder roll by
    default: lower moves each hand toward the middle) by the same step on both arms.
    """
    target = np.array(target, dtype=np.float64)
    half = len(target) // 2
    offset = {"left": 0, "right": half}
    for key in keys:
        if key in SIDE_KEYS:
            state.sides = SIDE_KEYS[key]
        elif family == "airec" and key in ("a", "d"):
            state.joint = (state.joint + (1 if key == "d" else -1)) % half
    for key in keys:
        if family == "tomm" and key in TOMM_AXIS_KEYS:
            axis, sign = TOMM_AXIS_KEYS[key]
            for side in state.sides:
                target[offset[side] + axis] += sign * config.step_m
        elif family == "airec" and key in ("w", "s"):
            sign = 1.0 if key == "w" else -1.0
            for side in state.sides:
                target[offset[side] + state.joint] += sign * config.step_rad
        elif key in SQUEEZE_KEYS:
            squeeze = SQUEEZE_KEYS[key]
            if family == "tomm":
                left_y, right_y = target[1], target[half + 1]
                toward_right = 1.0 if right_y > left_y else -1.0
                if "left" in state.sides:
                    target[1] += squeeze * toward_right * config.step_m
                if "right" in state.sides:
                    target[half + 1] -= squeeze * toward_right * config.step_m
            else:
                j = config.squeeze_joint - 1
                for side in state.sides:
                    target[offset[side] + j] -= squeeze * config.step_rad
    return target


def _pynput_usable() -> bool:
    from lerobot.utils.import_utils import _pynput_available
    from lerobot.utils.keyboard_input import pynput_can_capture

    return bool(_pynput_available) and pynput_can_capture()


class BimanualKeyboard(NoCalibrationMixin, NoFeedbackMixin, Teleoperator):
    config_class = BimanualKeyboardConfig
    name = "bimanual_keyboard"

    def __init__(self, config: BimanualKeyboardConfig):
        super().__init__(config)
        self.config = config
        self.listener = None
        self.backend: str | None = None
        self.events: Queue = Queue()
        self.held: set[str] = set()
        self.state = KeyboardState()
        self.robot = None
        self.target: np.ndarray | None = None

    @property
    def action_features(self) -> dict:
        return dict(self.robot.action_features) if self.robot is not None else {}

    @property
    def is_connected(self) -> bool:
        return self.backend is not None

    # key events from either backend ------------------------------------------------------
    def _on_press(self, key) -> None:
        self.events.put((_key_name(key), True))

    def _on_release(self, key) -> None:
        self.events.put((_key_name(key), False))

    def _on_terminal_key(self, name: str) -> None:
        self.events.put((name, None))  # a press with no release: one step

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        want = self.config.backend
        if want in ("auto", "pynput") and _pynput_usable():
            from pynput import keyboard

            self.listener = keyboard.Listener(on_press=self._on_press, on_release=self._on_release)
            self.listener.start()
            self.backend = "pynput"
        elif want in ("auto", "terminal") and sys.stdin.isatty():
            from lerobot.utils.keyboard_input import TerminalKeyListener

            logger.warning(
                "bimanual_keyboard: reading keys from the terminal (each press is one step). "
                "lerobot-record reads the same terminal for its own controls; for hold-to-move "
                "keys run on an X11 desktop with `pip install pynput`."
            )
            self.listener = TerminalKeyListener(self._on_terminal_key)
            self.listener.start()
            self.backend = "terminal"
        else:
            raise ConnectionError(
                "bimanual_keyboard has no keyboard backend here: "
                + ("pynput cannot capture keys (it needs `pip install pynput` and an X11, macOS or Windows desktop)"
                   if want != "terminal" else "terminal backend requested")
                + (" and stdin is not an interactive terminal." if want != "pynput" else ".")
                + " Run it from a desktop session or a terminal, or record with --teleop.type=bimanual_scripted."
            )

    def _drain(self) -> list[str]:
        pressed_now: list[str] = []
        while True:
            try:
                key, down = self.events.get_nowait()
            except Empty:
                break
            if key is None:
                continue
            if down is None:
                pressed_now.append(key)
            elif down:
                self.held.add(key)
                pressed_now.append(key)
            else:
                self.held.discard(key)
        # held keys act every step; a key pressed and released between two steps acts once
        return sorted(self.held | set(pressed_now))

    @check_if_not_connected
    def get_action(self) -> dict:
        if self.robot is None or not self.robot.is_connected:
            self.robot = sim_registry.lookup(self.config.robot_id)
            self.target = None
        if self.target is None or self.robot.episode_steps == 0:
            obs = self.robot.get_observation()  # start from where the hands are
            self.target = np.asarray([obs[n] for n in self.robot.action_keys], dtype=np.float64)
        self.target = apply_keys(self.robot.family, self.target, self._drain(), self.state, self.config)
        return {n: float(v) for n, v in zip(self.robot.action_keys, self.target, strict=True)}

    @check_if_not_connected
    def disconnect(self) -> None:
        if self.listener is not None:
            self.listener.stop()
        self.listener = None
        self.backend = None


def _key_name(key) -> str | None:
    """pynput key -> the names `apply_keys` uses (characters; special keys by their name)."""
    char = getattr(key, "char", None)
    if char:
        return char.lower()
    name = getattr(key, "name", None)
    return name if name else (key if isinstance(key, str) else None)


__all__ = ["BimanualKeyboard", "apply_keys"]

"""Config of the person-operated keyboard teleoperator for the sims."""

from __future__ import annotations

from dataclasses import dataclass

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("bimanual_keyboard")
@dataclass
class BimanualKeyboardConfig(TeleoperatorConfig):
    """Move the left hand, the right hand or both, and squeeze, from the keyboard.

    Keys (chosen to stay clear of lerobot-record's own controls: arrows, Esc, n, r, q):
      1 / 2 / 3  act on the left hand, the right hand, both hands (default: both)
      TOMM (hand positions):  w / s  x +/-,  a / d  y +/-,  i / k  z up/down
      AIREC (joint angles):   a / d  choose joint 1..6,  w / s  that joint +/-
      g / h      squeeze (hands toward each other) / release

    Attributes:
        robot_id: the `--robot.id` of the sim robot to drive (empty: the only connected one);
            the targets start from that robot's present state.
        step_m: TOMM hand displacement per 10 Hz step while a key is held (metres).
        step_rad: AIREC joint displacement per step (radians).
        squeeze_joint: AIREC joint (1..6) that squeezing lowers on both (mirrored) arms; 2 = shoulder roll, which brings the hands together.
        backend: `auto` (pynput where it can capture, else the terminal), `pynput` (hold keys
            to move), `terminal` (each key press is one step; terminals report no releases).
    """

    robot_id: str | None = None
    step_m: float = 0.005
    step_rad: float = 0.02
    squeeze_joint: int = 2
    backend: str = "auto"

    def __post_init__(self):
        if self.backend not in ("auto", "pynput", "terminal"):
            raise ValueError(f"backend must be auto, pynput or terminal, got {self.backend!r}")
        if not 1 <= self.squeeze_joint <= 6:
            raise ValueError(f"squeeze_joint must be 1..6, got {self.squeeze_joint}")

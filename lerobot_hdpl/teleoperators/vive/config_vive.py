"""Config of the HTC Vive controllers that taught TOMM's hands (paper section V-A)."""

from __future__ import annotations

from dataclasses import dataclass, field

from lerobot.teleoperators import TeleoperatorConfig


@TeleoperatorConfig.register_subclass("vive")
@dataclass
class ViveConfig(TeleoperatorConfig):
    """Two HTC Vive controllers, one per TOMM hand, through SteamVR (`pip install openvr`).

    While a controller's trigger is held, its hand follows the controller's displacement since
    the trigger went down, scaled by `scale`; released, the hand holds still (clutching, so the
    operator can re-centre). SteamVR's tracking frame (x right, y up, z toward the operator) is
    mapped to the robot's world frame (x forward, y left, z up).

    Attributes:
        left_controller_serial / right_controller_serial: SteamVR serial numbers; empty: the
            first two controllers found, ordered left to right as the operator holds them.
        scale: robot metres per controller metre.
        left_home / right_home: hand positions (world frame, metres) held before the first
            clutch; the paper's start pose.
        trigger_threshold: trigger value (0..1) above which a controller is engaged.
    """

    left_controller_serial: str | None = None
    right_controller_serial: str | None = None
    scale: float = 1.0
    left_home: list[float] = field(default_factory=lambda: [0.45, 0.25, 0.25])
    right_home: list[float] = field(default_factory=lambda: [0.45, -0.25, 0.25])
    trigger_threshold: float = 0.5

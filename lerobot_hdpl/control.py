"""Low-level command interpolation shared by the simulated and the real robots.

The policy runs at 10 Hz; the low-level controller sends commands at 50 Hz, moving from the
current command to the newly predicted one along a straight line (Eq. 3 of the paper).
"""

from __future__ import annotations

import numpy as np

POLICY_PERIOD_S = 0.1
"""Time between two policy commands (10 Hz inference, paper section III-D)."""

LOW_LEVEL_RATE_HZ = 50
"""Rate of the interpolated commands sent to the arms (paper section V-A)."""


def interpolate_command(q0: np.ndarray, q1: np.ndarray, t: float, period_s: float = POLICY_PERIOD_S) -> np.ndarray:
    """Eq. 3: q(t) = (q1 - q0) * min(1, max(0, t / period)) + q0.

    `t` is the time since the new command q1 arrived; before it, q0 is held, after one policy
    period q1 is held.
    """
    alpha = min(1.0, max(0.0, t / period_s))
    q0 = np.asarray(q0, dtype=np.float64)
    q1 = np.asarray(q1, dtype=np.float64)
    return (q1 - q0) * alpha + q0


def interpolation_waypoints(
    q0: np.ndarray, q1: np.ndarray, rate_hz: int = LOW_LEVEL_RATE_HZ, period_s: float = POLICY_PERIOD_S
) -> np.ndarray:
    """The low-level commands sent during one policy period, Eq. 3 sampled at `rate_hz`.

    Returns an array (n, dim) with n = rate_hz * period_s; the last row equals q1.
    """
    n = int(round(rate_hz * period_s))
    times = period_s * np.arange(1, n + 1) / n
    return np.stack([interpolate_command(q0, q1, t, period_s) for t in times])

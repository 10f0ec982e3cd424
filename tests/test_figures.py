"""What `lerobot-hdpl figures` measures from an episode (the figures themselves are drawn in the
quick reproduction test, from real checkpoints)."""

import numpy as np

from lerobot_hdpl.figures import LIFT_DESCENT_M, LIFT_RISE_M, lift_steps


def _hand(start: float, low: float, down_at: int, up_at: int, steps: int = 100) -> np.ndarray:
    """A hand that starts at `start`, is at `low` from `down_at`, and rises 1.2 cm per step from `up_at`."""
    z = np.full(steps, start)
    z[down_at:] = low
    z[up_at:] = low + 0.012 * np.arange(1, steps - up_at + 1)
    return z


def test_lift_steps_finds_when_each_hand_rises_from_the_box():
    left = _hand(0.27, 0.13, down_at=30, up_at=50)
    right = _hand(0.27, 0.13, down_at=32, up_at=60)
    heights = np.stack([left, right, np.zeros_like(left)], axis=1)
    # More than 3 cm above the lowest point: the third step of the rise (3.6 cm).
    assert LIFT_RISE_M == 0.03
    assert lift_steps(heights) == [52, 62]


def test_a_hand_that_never_went_down_to_the_box_has_not_lifted():
    rising_from_home = 0.27 + 0.01 * np.arange(100)  # up from the start, never down first
    stays_down = _hand(0.27, 0.13, down_at=30, up_at=100)
    heights = np.stack([rising_from_home, stays_down, np.zeros(100)], axis=1)
    assert lift_steps(heights) == [None, None]
    # A dip shallower than LIFT_DESCENT_M is not a reach to the box either.
    shallow = _hand(0.27, 0.27 - LIFT_DESCENT_M / 2, down_at=30, up_at=50)
    assert lift_steps(np.stack([shallow, shallow, np.zeros(100)], axis=1)) == [None, None]

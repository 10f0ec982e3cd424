"""Eq. 3 of the paper: the 10 Hz command is upsampled to 50 Hz by
q(t) = (q1 - q0) * min(1, max(0, t / 0.1)) + q0."""

import numpy as np
import pytest

from lerobot_hdpl.control import LOW_LEVEL_RATE_HZ, POLICY_PERIOD_S, interpolate_command, interpolation_waypoints


def test_eq3_endpoints_and_linear_ramp():
    """Eq. 3: q(0) = q0, q(0.1 s) = q1, linear in between."""
    q0, q1 = np.array([0.0, 1.0, -2.0]), np.array([1.0, 3.0, 2.0])
    np.testing.assert_allclose(interpolate_command(q0, q1, 0.0), q0)
    np.testing.assert_allclose(interpolate_command(q0, q1, POLICY_PERIOD_S), q1)
    np.testing.assert_allclose(interpolate_command(q0, q1, 0.025), q0 + 0.25 * (q1 - q0))
    np.testing.assert_allclose(interpolate_command(q0, q1, 0.07), q0 + 0.7 * (q1 - q0))


@pytest.mark.parametrize("t", [-0.5, -1e-6, 0.1 + 1e-6, 0.3, 10.0])
def test_eq3_clamps_outside_one_period(t):
    """Eq. 3's min(1, max(0, t / 0.1)): q0 is held before the command, q1 after one period."""
    q0, q1 = np.array([0.2, -0.4]), np.array([1.2, 0.6])
    expected = q0 if t < 0 else q1
    np.testing.assert_allclose(interpolate_command(q0, q1, t), expected)


def test_eq3_waypoints_at_50hz():
    """Eq. 3 sampled at 50 Hz: 5 commands per 10 Hz step, evenly spaced, ending at q1."""
    q0, q1 = np.zeros(6), np.arange(6.0)
    w = interpolation_waypoints(q0, q1)
    assert LOW_LEVEL_RATE_HZ == 50
    assert w.shape == (5, 6)
    np.testing.assert_allclose(w[-1], q1)
    np.testing.assert_allclose(np.diff(w, axis=0), np.tile(q1 / 5, (4, 1)))
    np.testing.assert_allclose(w[0], q1 / 5)

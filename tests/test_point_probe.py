"""The point probe's numbers: whether first-step attention points tell where the box stands."""

import numpy as np
import pytest

from lerobot_hdpl.experiments.point_probe import PointProbe


def _probe(points: np.ndarray, box_y: np.ndarray) -> PointProbe:
    n = len(box_y)
    box_xy = np.stack([np.full(n, 0.52), box_y], axis=1)
    return PointProbe(["cardboard"] * n, box_xy, points, np.zeros((2, 8, 8, 3), np.uint8))


def test_points_that_never_move_read_out_nothing_of_the_box():
    rng = np.random.default_rng(0)
    box_y = rng.choice([-0.05, 0.0, 0.05], 30) + rng.uniform(-0.01, 0.01, 30)
    fixed = np.broadcast_to(rng.uniform(0, 1, (1, 2, 5, 2)), (30, 2, 5, 2)).copy()
    probe = _probe(fixed, box_y)
    assert probe.point_spread().max() < 1e-12
    # Only the bias is left: leave-one-out predicts each reset by the others' mean.
    n = len(box_y)
    assert probe.readout_rms_m(1) == pytest.approx(np.std(box_y) * n / (n - 1), rel=1e-9)
    assert probe.summary()["box_y_readout_rms_m"] >= probe.box_spread_m(1)


def test_a_point_on_the_box_edge_reads_out_where_the_box_stands():
    rng = np.random.default_rng(1)
    box_y = rng.uniform(-0.06, 0.06, 30)
    points = np.broadcast_to(rng.uniform(0, 1, (1, 2, 5, 2)), (30, 2, 5, 2)).copy()
    # The left image's point 2 sits on the box's edge: 6 pixels of 64 per 5 cm, as in AIREC's crops.
    points[:, 0, 2, 0] = 0.6 - box_y * (6 / 64) / 0.05 + rng.normal(0, 0.002, 30)
    probe = _probe(points, box_y)
    assert probe.point_spread()[0, 2] > 0.05 and probe.point_spread()[1].max() < 1e-12
    assert probe.readout_rms_m(1) < 0.2 * probe.box_spread_m(1)


def test_the_readout_needs_three_resets():
    with pytest.raises(ValueError, match="at least 3 resets"):
        _probe(np.zeros((2, 2, 5, 2)), np.array([0.0, 0.05])).readout_rms_m(1)

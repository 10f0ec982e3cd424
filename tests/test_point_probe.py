"""The point and reach probes' numbers: whether the attention points tell where the box stands, and whether the reach follows it."""

import numpy as np
import pytest

from lerobot_hdpl.experiments.point_probe import PointProbe, ReachProbe, loo_readout_rms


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


def _reach(box_y: np.ndarray, widths: np.ndarray, hands: np.ndarray, states: dict | None = None) -> ReachProbe:
    box_xy = np.stack([np.full(len(box_y), 0.52), box_y], axis=1)
    still = np.broadcast_to(hands[:, :1], hands.shape).copy()  # a demonstrator that never moves
    return ReachProbe(box_xy, widths, hands, still, states or {})


def _hands_closing_on(box_y: np.ndarray, widths: np.ndarray, steps: int, arrive: int) -> np.ndarray:
    """(N, steps, 2, 3): both hands at +-30 cm, moving straight to the box's faces by step `arrive`."""
    frac = np.clip(np.arange(steps) / arrive, 0, 1)[None, :]
    hands = np.zeros((len(box_y), steps, 2, 3))
    hands[:, :, 0, 1] = 0.30 + frac * (box_y[:, None] + widths[:, None] / 2 - 0.30)
    hands[:, :, 1, 1] = -0.30 + frac * (box_y[:, None] - widths[:, None] / 2 + 0.30)
    return hands


def test_a_reach_that_closes_on_the_box_follows_it_and_a_still_one_does_not():
    # Every position with every width, twice: where the box stands tells nothing of its width.
    box_y, widths = np.tile([-0.05, 0.0, 0.05], 6), np.tile(np.repeat([0.22, 0.26, 0.32], 3), 2)
    reach = _reach(box_y, widths, _hands_closing_on(box_y, widths, steps=12, arrive=8))
    gain, width = reach.sideways_gain(), reach.width_gain()
    assert gain.shape == (12, 2) and width.shape == (12,)
    assert np.allclose(gain[0], 0.0) and np.allclose(gain[8:], 1.0)  # home pose, then on the faces
    assert np.allclose(gain[4], 0.5)  # half way there
    assert np.allclose(width[8:], 1.0)
    assert np.allclose(reach.sideways_gain(demonstrator=True), 0.0)  # the still hands of `_reach`
    assert np.allclose(reach.width_gain(demonstrator=True), 0.0)


def test_the_width_gain_needs_more_than_one_width():
    box_y = np.array([-0.05, 0.0, 0.05, 0.0])
    widths = np.full(4, 0.348)
    assert _reach(box_y, widths, _hands_closing_on(box_y, widths, 5, 3)).width_gain() is None


def test_steps_after_an_episode_ended_are_left_out_and_too_few_resets_give_none():
    box_y = np.array([-0.05, 0.0, 0.05, -0.05, 0.05])
    widths = np.full(5, 0.26)
    hands = _hands_closing_on(box_y, widths, steps=6, arrive=2)
    hands[0, 3:] = np.nan  # these two episodes ended after 3 and 4 steps
    hands[1, 4:] = np.nan
    reach = _reach(box_y, widths, hands)
    gain = reach.sideways_gain()
    assert np.allclose(gain[2:4], 1.0)
    assert np.allclose(gain[4:], 1.0)  # three resets still run
    hands[2, 4:] = np.nan
    summary = _reach(box_y, widths, hands).summary()
    assert summary["policy"]["sideways_gain"]["left"][4:] == [None, None]  # two left: no slope
    assert summary["last_step"]["policy"]["sideways_gain"]["left"] is None
    assert summary["policy"]["width_gain"] is None and summary["steps"] == 6


def test_hidden_states_read_out_the_box_only_where_they_carry_it():
    rng = np.random.default_rng(3)
    n, steps, dims = 30, 3, 64  # more dimensions than resets, as an LSTM's state
    box_y = rng.uniform(-0.05, 0.05, n)
    # An LSTM-like state: a few causes mixed into every unit through tanh, plus noise. The blind
    # state's causes leave the box out.
    nuisance = rng.normal(size=(n, steps, 3))
    mixing = rng.normal(size=(4, dims)) * 0.5
    seeing_causes = np.concatenate([np.broadcast_to(box_y[:, None, None] * 20, (n, steps, 1)), nuisance], axis=-1)
    seeing = np.tanh(seeing_causes @ mixing) + rng.normal(0, 0.05, (n, steps, dims))
    blind = np.tanh(nuisance @ mixing[1:]) + rng.normal(0, 0.05, (n, steps, dims))
    reach = _reach(box_y, np.full(n, 0.26), np.zeros((n, steps, 2, 3)), {"left_h": blind, "right_h": seeing})
    readout, spread = reach.state_readout_rms_m(), np.std(box_y)
    assert readout["left_h"].min() > 0.8 * spread
    assert readout["right_h"].max() < 0.3 * spread
    assert set(reach.summary()["last_step"]["policy"]["state_box_y_readout_rms_m"]) == {"left_h", "right_h"}


def test_the_ridge_readout_equals_refitting_without_each_reset():
    rng = np.random.default_rng(4)
    features, target = rng.normal(size=(12, 20)), rng.normal(size=12)
    scaled = (features - features.mean(axis=0)) / (features.std(axis=0) + 1e-8)
    design = np.concatenate([scaled, np.ones((12, 1))], axis=1)
    penalty = np.diag([1.0] * 20 + [0.0])
    errors = []
    for held_out in range(12):
        kept = np.arange(12) != held_out
        weights = np.linalg.solve(design[kept].T @ design[kept] + penalty, design[kept].T @ target[kept])
        errors.append(design[held_out] @ weights - target[held_out])
    assert loo_readout_rms(features, target, ridge=1.0) == pytest.approx(np.sqrt(np.mean(np.square(errors))), rel=1e-9)

"""What `lerobot-hdpl open-loop` measures from a teacher-forced episode (the command itself runs in
the quick reproduction test, on its real checkpoint and dataset)."""

import numpy as np
import pytest

from lerobot_hdpl.experiments.open_loop import OpenLoopEpisode, mean_errors, point_steps, side_errors

STATE = ["left_joint_1", "left_joint_2", "left_force", "right_joint_1", "right_joint_2", "right_force"]
ACTION = ["left_joint_1", "left_joint_2", "right_joint_1", "right_joint_2"]


def test_a_point_that_flips_between_two_places_moves_far_more_per_step():
    steps = 20
    flipping = np.where(np.arange(steps) % 2 == 0, 0.28, 0.72)  # x jumps every step, y stays on the top row
    sliding = np.linspace(0.2, 0.6, steps)  # follows an arm: 0.4 over the episode
    points = np.zeros((steps, 3, 2))
    points[:, 0, 0] = flipping
    points[:, 1, 0] = sliding
    points[:, 1, 1] = 0.5
    points[:, 2] = 0.5  # never moves
    np.testing.assert_allclose(point_steps(points), [0.44, 0.4 / (steps - 1), 0.0], atol=1e-12)


def _episode(steps: int = 10) -> OpenLoopEpisode:
    rng = np.random.default_rng(0)
    recorded = rng.random((steps, 4))
    predicted = recorded.copy()
    predicted[:, :2] += 0.02  # the left commands miss by 0.02, the right ones not at all
    measured = rng.random((steps, 6))
    state_pred = np.empty_like(measured)
    state_pred[:-1] = measured[1:]  # predicted at t for t + 1: exact ...
    state_pred[:-1, 2] += 0.1  # ... but the left touch, 0.1 off
    state_pred[:-1, 3:5] -= 0.05  # ... and the right joints, 0.05 off
    points = {side: np.full((steps, 2, 2), 0.5) for side in ("left", "right")}
    trace = {"state_pred": state_pred, "left_points": points["left"], "right_points": points["right"],
             "left_points_pred": points["left"] + np.array([0.03, 0.04]), "right_points_pred": points["right"]}
    return OpenLoopEpisode(3, STATE, ACTION, recorded, predicted, measured, trace)


def test_side_errors_split_commands_motion_touch_and_points_by_side():
    errors = side_errors(_episode())
    left, right = errors["left"], errors["right"]
    assert left["command_error"] == pytest.approx(0.02) and right["command_error"] == pytest.approx(0.0)
    # Motion entries are the commanded ones (named in the action); the force is touch.
    assert left["motion_error"] == pytest.approx(0.0) and left["touch_error"] == pytest.approx(0.1)
    assert right["motion_error"] == pytest.approx(0.05) and right["touch_error"] == pytest.approx(0.0)
    assert left["point_error"] == pytest.approx(0.05) and right["point_error"] == pytest.approx(0.0)  # |(0.03, 0.04)|
    assert left["point_steps"] == [0.0, 0.0]


def test_mean_errors_average_episodes_point_by_point():
    first = {"command_error": 0.01, "touch_error": None, "point_steps": [0.1, 0.0]}
    second = {"command_error": 0.03, "touch_error": None, "point_steps": [0.3, 0.2]}
    assert mean_errors([first, second]) == {"command_error": pytest.approx(0.02), "touch_error": None,
                                            "point_steps": [0.2, 0.1]}

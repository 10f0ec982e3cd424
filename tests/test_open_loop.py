"""What `lerobot-hdpl open-loop` measures from a teacher-forced episode (the command itself runs in
the quick reproduction test, on its real checkpoint and dataset)."""

import numpy as np
import pytest

from lerobot_hdpl.experiments.open_loop import (
    OpenLoopEpisode,
    box_following,
    box_sideways_m,
    mean_errors,
    point_steps,
    side_errors,
)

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


TOMM_STATE = ["left_hand_x", "left_hand_y", "left_force", "right_hand_x", "right_hand_y", "right_force"]
TOMM_ACTION = ["left_hand_x", "left_hand_y", "right_hand_x", "right_hand_y"]


def _reaching_episodes(box_y: np.ndarray, copy_measured: bool, steps: int = 12) -> list[OpenLoopEpisode]:
    """Hands that arrive sideways at the box over the steps; the measured position lags the command
    by one step. The predicted command either matches the recording or copies the measured position."""
    runs = []
    arrival = np.clip(np.arange(steps + 1) / 8, 0, 1)  # the share of the box's offset reached by step t
    for y in box_y:
        command = np.zeros((steps, 4))
        command[:, 1] = 0.3 + y * arrival[1:]  # left hand y
        command[:, 3] = -0.3 + y * arrival[1:]
        command[:, [0, 2]] = 0.5 + 0.2 * y  # x moves with the box too, but less
        state = np.zeros((steps, 6))  # the forces stay 0
        state[:, [0, 1, 3, 4]] = np.vstack([[0.5 + 0.2 * y, 0.3, 0.5 + 0.2 * y, -0.3], command[:-1]])
        predicted = state[:, [0, 1, 3, 4]].copy() if copy_measured else command.copy()
        runs.append(OpenLoopEpisode(0, TOMM_STATE, TOMM_ACTION, command, predicted, state, {}, state))
    return runs


def test_box_following_tells_a_model_s_own_steps_from_the_measured_position_it_copies():
    box_y = np.array([-0.05, 0.0, 0.05, -0.05, 0.0, 0.05])
    faithful = box_following(_reaching_episodes(box_y, copy_measured=False), box_y)
    copying = box_following(_reaching_episodes(box_y, copy_measured=True), box_y)
    for following in (faithful, copying):
        assert [following[side]["command"] for side in ("left", "right")] == ["left_hand_y", "right_hand_y"]
        # The recording reaches the box: gain 1 once arrived, its departures add up to the whole reach.
        assert following["left"]["recorded_gain"][-1] == pytest.approx(1.0)
        assert following["left"]["arrival_step"] == 6  # the first step the recording is 80% of the way
        assert following["left"]["recorded_departure_gain"][-1] == pytest.approx(1.0)
    assert faithful["right"]["predicted_departure_gain"][-1] == pytest.approx(1.0)
    # A model that copies the measured position still has command gain ~1 under teacher forcing ...
    assert copying["right"]["predicted_gain"][-1] == pytest.approx(1.0)
    assert copying["right"]["predicted_gain"][4] == pytest.approx(4 / 8)  # one step behind the recording's 5/8
    # ... but adds nothing of its own: closed loop it would never leave the start.
    assert np.allclose(copying["right"]["predicted_departure_gain"], 0.0)
    # One position, or too few episodes: nothing to regress on.
    assert box_following(_reaching_episodes(np.zeros(4), copy_measured=False), np.zeros(4)) is None
    assert box_following(_reaching_episodes(box_y[:2], copy_measured=False), box_y[:2]) is None


def test_box_positions_come_from_the_dataset_protocol(tmp_path):
    import json

    episodes = [{"episode_index": i, "condition": {"object": obj, "position_index": p}}
                for i, (obj, p) in enumerate([("cardboard_26cm", 0), ("cardboard_32cm", 1), ("cardboard_26cm", 2)])]
    (tmp_path / "meta").mkdir()
    (tmp_path / "meta" / "hdpl_protocol.json").write_text(json.dumps({"robot": "tomm", "episodes": episodes}))
    # TOMM's table positions: right of centre (-y), centre, left of centre.
    np.testing.assert_allclose(box_sideways_m(tmp_path, [2, 0, 1]), [0.05, -0.05, 0.0])
    assert box_sideways_m(tmp_path / "elsewhere", [0]) is None
    assert box_sideways_m(tmp_path, [0, 1, 3]) is None  # episode 3 was recorded after collect: no condition

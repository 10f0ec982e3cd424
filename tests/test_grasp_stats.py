"""What `lerobot-hdpl figures` measures of a grasp (experiments/grasp_stats.py; the figures themselves
are drawn in the quick reproduction test, from real checkpoints)."""

import numpy as np
import pytest

from lerobot_hdpl.experiments.grasp_stats import (
    LIFT_DESCENT_M,
    LIFT_RISE_M,
    TOUCH_FORCE_N,
    TOUCH_GAP_M,
    GraspTrace,
    by_outcome,
    lift_steps,
    markdown,
    touch_steps,
)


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


def test_touch_steps_finds_each_hand_at_its_face_or_none():
    closing = np.array([0.05, 0.02, 0.002, 0.0008, -0.004, -0.012])  # within 1 mm of its face on step 3
    stops_short = np.full(6, 0.014)  # held 14 mm outside, as the 25 mm run's left hand right of centre
    assert TOUCH_GAP_M == 0.001
    assert touch_steps(np.stack([closing, stops_short], axis=1)) == [3, None]


def _traced_expert_episode(env, seed: int, make_expert=None, edit_command=None) -> dict:
    """`env`'s demonstrator episode of `seed` through a GraspTrace, its summary row; `make_expert(env)`
    replaces the demonstrator after reset, `edit_command(step, command)` changes each command in place."""
    try:
        env.reset(seed=seed)
        if make_expert is not None:
            env.expert = make_expert(env)
        trace, info = GraspTrace(), {}
        for step in range(env.episode_steps):
            trace.keep(env)
            command = env.expert_action()
            if edit_command is not None:
                edit_command(step, command)
            _, _, terminated, truncated, info = env.step(command)
            if terminated or truncated:
                break
        return trace.summary(info["outcome"])
    finally:
        env.close()


def _demonstration_grasp(squeeze_m: tuple[float, float] | None = None, late_right_from: int | None = None) -> dict:
    """The AIREC demonstrator's blue-box episode of seed 1 through a GraspTrace, optionally pressing
    `squeeze_m` past the faces, or with the right arm held still for 10 steps (1 s) from `late_right_from`."""
    from lerobot_hdpl.envs.airec import AirecBoxLiftEnv, AirecExpert

    make_expert = edit_command = None
    if squeeze_m is not None:
        expert = type("PressingLess", (AirecExpert,), {"SQUEEZE_DEPTH_M": squeeze_m})

        def make_expert(env):
            return expert(env.robot, env.condition, env.box_start_pos, np.random.default_rng(1))
    if late_right_from is not None:
        held = []

        def edit_command(step, command):
            if late_right_from <= step < late_right_from + 10:
                if not held:  # the command at the window's first step, kept for all ten
                    held.append(command[6:].copy())
                command[6:] = held[0]
    return _traced_expert_episode(AirecBoxLiftEnv(task="blue"), 1, make_expert, edit_command)


@pytest.mark.slow
def test_the_grasp_numbers_tell_a_weak_squeeze_from_a_late_hand():
    """docs/investigations.md, "Why the AIREC grasps fall": the two kinds of fall differ in these numbers."""
    plain = _demonstration_grasp()
    assert plain["outcome"] == "success" and plain["lift_lag_steps"] == 0
    assert min(plain["squeeze_n"]) > 20.0  # the pads pressed 2-3 cm past the faces
    assert plain["command_jitter"] < 0.01 and plain["max_tilt_deg"] < 3.0 and plain["max_hand_gap_cm"] < 1.0
    assert all(1.0 < h < 5.0 for h in plain["palm_above_box_centre_cm"])  # above the centre, on the faces

    weak = _demonstration_grasp(squeeze_m=(0.005, 0.005))
    assert max(weak["squeeze_n"]) < 0.6 * min(plain["squeeze_n"]), (weak["squeeze_n"], plain["squeeze_n"])
    assert weak["lift_lag_steps"] == 0

    late = _demonstration_grasp(late_right_from=plain["lift_steps"][0] - 6)  # about where the lift command starts
    assert late["lift_lag_steps"] >= 5 and late["max_hand_gap_cm"] > 3.0, late
    assert late["squeeze_n"] is not None


def test_by_outcome_takes_medians_over_the_episodes_that_have_each_number():
    def row(outcome, lag, squeeze, left=10, right=12, touched=(5, 7)):
        lag_of_touch = None if None in touched else touched[1] - touched[0]
        return {"outcome": outcome, "lift_steps": [left, right], "lift_lag_steps": lag, "box_up_step": 20,
                "squeeze_n": squeeze, "palm_above_box_centre_cm": None, "command_jitter": 0.01,
                "max_tilt_deg": 5.0, "max_hand_gap_cm": 2.0, "closest_face_gap_cm": [-1.0, -0.5],
                "touch_steps": list(touched), "touch_lag_steps": lag_of_touch, "lift_opening_cm": 0.3}

    rows = [row("fall", 2, [10.0, 20.0]), row("fall", 6, [30.0, 40.0], touched=(5, 11)),
            row("fall", None, None, right=None, touched=(None, 9)), row("success", 0, [33.0, 33.0])]
    summary = by_outcome(rows)
    assert summary["fall"]["episodes"] == 3 and summary["fall"]["one_hand_never_lifted"] == 1
    assert summary["fall"]["lift_lag_steps"] == 4.0
    assert summary["fall"]["squeeze_n"] == [20.0, 30.0]  # per hand, the two episodes that have it
    assert summary["fall"]["palm_above_box_centre_cm"] is None
    assert summary["success"]["one_hand_never_lifted"] == 0
    assert summary["fall"]["touch_lag_steps"] == 4.0  # the two episodes where both touched: 2 and 6
    assert summary["fall"]["hands_never_touched"] == [1, 0] and summary["success"]["hands_never_touched"] == [0, 0]
    table = markdown(rows, [row("success", 0, [33.0, 33.0])])
    assert "| policy | fall | 3 | 4 | 1 | 20 / 30 |" in table
    assert "| demonstrator | success | 1 | 0 | 0 | 33 / 33 |" in table
    assert table.splitlines()[2].endswith("| 2 | -1 / -0.5 | 4 | 1 / 0 | 0.3 |")


def _tomm_grasp(planned_width_m: float | None = None) -> dict:
    """The TOMM demonstrator's episode of seed 3 on the untaught 22 cm box through a GraspTrace; with
    `planned_width_m`, its hands planned for a box that wide instead, as a policy that closes to a
    taught box's span."""
    import dataclasses
    from types import SimpleNamespace

    from lerobot_hdpl.envs.tomm import TommBoxLiftEnv, TommExpert

    def planned_for_another_width(env):
        planned = SimpleNamespace(condition=dataclasses.replace(env.condition, width_m=planned_width_m),
                                  box_start_pos=env.box_start_pos, robot=env.robot, ease_grip=env.ease_grip,
                                  squeeze_depth_m=env.squeeze_depth_m, guarded_close=env.guarded_close,
                                  stay_after_release=env.stay_after_release)
        return TommExpert(planned, np.random.default_rng(3))

    env = TommBoxLiftEnv(task="box_22cm", render_mode=None)
    return _traced_expert_episode(env, 3, planned_for_another_width if planned_width_m is not None else None)


def test_the_closest_face_gap_tells_hands_that_touched_from_hands_closed_to_a_wider_box():
    touched = _tomm_grasp()
    assert touched["outcome"] == "success"
    assert all(-3.0 < gap < -0.3 for gap in touched["closest_face_gap_cm"]), touched  # pressed past the faces
    assert None not in touched["touch_steps"] and abs(touched["touch_lag_steps"]) <= 5  # together-ish
    # Planned for the taught 32 cm box: the targets stop 16 cm minus the 1.4-2.4 cm squeeze from the
    # centre, 2.6-3.6 cm outside the 22 cm box's faces (the hands get to about 2.5), and never touch it.
    short = _tomm_grasp(planned_width_m=0.32)
    assert short["outcome"] == "fail" and short["squeeze_n"] is None
    assert all(2.0 < gap < 4.5 for gap in short["closest_face_gap_cm"]), short
    assert short["touch_steps"] == [None, None] and short["touch_lag_steps"] is None


def test_the_airec_touch_is_told_by_the_taxels_where_the_palm_stays_outside_the_face():
    """AIREC's hand point is its palm, which stays outside the face while the fingertip pads press it:
    the gap alone would say neither hand ever touched (as every AIREC grasps.md said before)."""
    from lerobot_hdpl.envs.airec import AirecBoxLiftEnv

    # Seed 0: the box right of centre, so the guarded close's right hand, the nearer, touches first.
    row = _traced_expert_episode(AirecBoxLiftEnv(task="cardboard", guarded_close=True, render_mode=None), 0)
    assert row["outcome"] == "success"
    assert all(gap > 100 * TOUCH_GAP_M for gap in row["closest_face_gap_cm"]), row  # palms never at the face
    assert None not in row["touch_steps"], row
    assert row["touch_lag_steps"] <= -5, row  # the right hand waits at its face for the left
    # Palms held 4 mm out, as AIREC's squeezing: the gap alone finds no touch, the felt force does.
    palms_outside = np.full((3, 2), 0.004)
    forces = np.array([[0.0, 0.0], [0.0, TOUCH_FORCE_N * 2], [TOUCH_FORCE_N * 2, TOUCH_FORCE_N * 2]])
    assert touch_steps(palms_outside) == [None, None]
    assert touch_steps(palms_outside, forces) == [2, 1]


def test_the_lift_opening_tells_hands_told_to_open_from_hands_told_to_squeeze():
    """AIREC's falls (docs/investigations.md, "The AIREC hands are told to open as they lift"): the
    commands move the hands out from the faces during the lift, where the demonstrator's keep pressing."""
    from lerobot_hdpl.envs.airec import AirecBoxLiftEnv

    plain = _traced_expert_episode(AirecBoxLiftEnv(task="blue", render_mode=None), 1)
    assert plain["outcome"] == "success" and abs(plain["lift_opening_cm"]) < 0.5, plain

    def open_as_it_lifts(env):
        up = []

        def edit(step, command):
            if not up and env.box_pos[2] - env.box_start_pos[2] > 0.005:
                up.append(step)
            if up:  # the shoulder rolls (joint 2 of each arm) turned out 0.03 rad more every step
                command[[1, 7]] += 0.03 * (step - up[0] + 1)
        return edit

    env = AirecBoxLiftEnv(task="blue", render_mode=None)
    opening = _traced_expert_episode(env, 1, edit_command=open_as_it_lifts(env))
    assert opening["outcome"] != "success" and opening["lift_opening_cm"] > 2.0, opening


@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_the_commanded_face_gaps_are_where_the_command_puts_the_hands(robot):
    from lerobot_hdpl.envs.registry import ENVS

    env = ENVS[robot](task="taught", render_mode=None)
    try:
        env.reset(seed=0)  # the arms stand at the command that holds their start pose
        np.testing.assert_allclose(env.commanded_face_gaps_m, env.face_gaps_m, atol=2e-3)
        start = env.face_gaps_m
        command = env.last_command
        command[1] += 0.05 if robot == "tomm" else 0.2  # TOMM: left hand y; AIREC: left shoulder roll, out
        env.step(command.astype(np.float32))
        told, moved = env.commanded_face_gaps_m - start, env.face_gaps_m - start
        assert abs(told[1]) < 2e-3 and abs(moved[1]) < 2e-3  # the right hand neither told nor moved
        if robot == "tomm":
            assert told[0] == pytest.approx(0.05, abs=1e-6)  # TOMM is commanded by its hand points
        assert told[0] > moved[0] + 0.005 > 0.005  # the hand is on its way out, not there yet
    finally:
        env.close()

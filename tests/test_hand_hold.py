"""`lerobot-hdpl hold` (experiments/hand_hold.py): which commands a hold replaces, with what, and
the command's records from a checkpoint."""

import json

import numpy as np
import pytest

from lerobot_hdpl.envs import ENVS
from lerobot_hdpl.experiments.hand_hold import PUSH_KEEP_M, PUSH_PAST_M, PUSH_STEP_M, HandHold, HandPush, held_episode

TOMM = ENVS["tomm"].robot_cls


def _hold(hand="right", from_step=2, steps=3, robot_cls=TOMM):
    return HandHold.for_hand(hand, list(robot_cls.action_names), list(robot_cls.state_names), from_step, steps)


def test_a_hold_matches_each_command_to_the_state_of_its_name():
    right = _hold("right")
    assert right.command_index == [3, 4, 5] and right.state_index == [5, 6, 7]  # TOMM: x, y, z of the hand
    airec = ENVS["airec"].robot_cls
    left = _hold("left", robot_cls=airec)
    assert [airec.action_names[i] for i in left.command_index] == [f"left_joint_{k}" for k in range(1, 7)]
    assert [airec.state_names[i] for i in left.state_index] == [f"left_joint_{k}" for k in range(1, 7)]


def test_the_held_hand_stays_where_it_was_measured_when_the_hold_began_and_nothing_else_changes():
    hold = _hold("right", from_step=2, steps=3)
    state = np.arange(10, dtype=np.float32)
    sent = []
    for step in range(7):
        command = np.full(6, 100.0 + step, dtype=np.float32)
        sent.append(hold(command, {"agent_pos": state + step}, step))
        assert command[0] == 100.0 + step  # the policy's own command is not changed in place
    sent = np.stack(sent)
    np.testing.assert_array_equal(sent[:, :3], 100.0 + np.arange(7)[:, None] * np.ones(3))  # left hand: the policy's
    np.testing.assert_array_equal(sent[2:5, 3:], np.tile([7.0, 8.0, 9.0], (3, 1)))  # held at step 2's measurement
    np.testing.assert_array_equal(sent[[0, 1, 5, 6], 3:], (100.0 + np.array([0, 1, 5, 6]))[:, None] * np.ones(3))
    np.testing.assert_array_equal(hold.held_at, [7.0, 8.0, 9.0])


@pytest.mark.parametrize(("hand", "from_step", "steps", "match"), [("middle", 0, 3, "hand must be one of"),
                                                                  ("left", -1, 3, "from_step >= 0"),
                                                                  ("left", 5, 0, "steps >= 1")])
def test_a_bad_hold_is_refused_by_name(hand, from_step, steps, match):
    with pytest.raises(ValueError, match=match):
        _hold(hand, from_step, steps)


def test_a_hand_without_a_measured_twin_cannot_be_held():
    with pytest.raises(ValueError, match="need state entries of the same names"):
        HandHold.for_hand("left", ["left_gripper"], ["left_joint_1"], 0, 1)


def test_a_push_sends_the_hand_past_its_face_by_what_its_palm_reads_until_it_touches_then_lets_go():
    right = HandPush.for_hand("right", list(TOMM.action_names), list(TOMM.state_names), from_step=2, steps=2)
    assert (right.command_index, right.state_index, right.proximity_index, right.inward) == (4, 6, 9, 1.0)
    left = HandPush.for_hand("left", list(TOMM.action_names), list(TOMM.state_names), from_step=0, steps=1)
    assert (left.command_index, left.state_index, left.proximity_index, left.inward) == (1, 1, 4, -1.0)
    # the right hand's measured y and its palm's proximity reading, step by step: nothing sensed
    # (10 cm), 4 mm from the face, contact at step 4, and on
    y = [-0.30, -0.29, -0.28, -0.20, -0.196, -0.196, -0.196, -0.196]
    proximity = [0.1, 0.1, 0.1, 0.004, 0.0, 0.0, 0.0, 0.0]
    sent = []
    for step in range(8):
        state = np.zeros(10, dtype=np.float32)
        state[6], state[9] = y[step], proximity[step]
        command = np.full(6, 0.5, dtype=np.float32)
        sent.append(right(command, {"agent_pos": state}, step))
        assert command[4] == 0.5  # the policy's own command is not changed in place
    sent = np.stack(sent)
    np.testing.assert_array_equal(np.delete(sent, 4, axis=1), 0.5)  # x, z and the other hand: the policy's
    expected_y = [0.5, 0.5,  # before the push
                  np.float32(-0.28) + PUSH_STEP_M,  # far: at most PUSH_STEP_M a step
                  np.float32(-0.20) + np.float32(0.004) + PUSH_PAST_M,  # near: past what the palm reads
                  np.float32(-0.196) + PUSH_KEEP_M, np.float32(-0.196) + PUSH_KEEP_M,  # kept on for 2 steps
                  0.5, 0.5]  # then the policy's again
    np.testing.assert_allclose(sent[:, 4], expected_y, atol=1e-6)
    assert right.touched_at == 4
    leftward = left(np.zeros(6, np.float32), {"agent_pos": np.r_[0.0, 0.2, 0.0, 0.0, 0.1, np.zeros(5)]}, 0)
    assert leftward[1] == pytest.approx(0.2 - PUSH_STEP_M)  # the left hand closes towards -y


def test_a_push_needs_a_hand_commanded_along_y_and_a_proximity_sensor():
    airec = ENVS["airec"].robot_cls
    with pytest.raises(ValueError, match="a push needs a hand commanded along y and a palm proximity sensor"):
        HandPush.for_hand("left", list(airec.action_names), list(airec.state_names), 0, 1)
    with pytest.raises(ValueError, match="steps >= 1"):
        HandPush.for_hand("left", list(TOMM.action_names), list(TOMM.state_names), 0, 0)


@pytest.fixture(scope="module")
def untrained_checkpoint(tmp_path_factory, untrained_tomm_checkpoint):
    return untrained_tomm_checkpoint(tmp_path_factory.mktemp("hold"))[0]


def test_in_closed_loop_the_sim_gets_the_held_position(untrained_checkpoint):
    from lerobot_hdpl.experiments.closed_loop import load_policy

    policy, pre, untrained_post = load_policy(untrained_checkpoint)

    def closing(post):
        """The untrained policy's commands, its right hand sent 5 mm further out (-y) each step:
        on its own an untrained policy barely moves, and a hold would change nothing to see."""
        step = iter(range(1000))

        def post_closing(output):
            action = post(output)
            action[0, 4] -= 0.005 * next(step)
            return action
        return post_closing

    _, free, _ = held_episode(policy, pre, closing(untrained_post), "tomm", "box_22cm", 1000, None)
    hold = _hold("right", from_step=10, steps=4)
    _, held, row = held_episode(policy, pre, closing(untrained_post), "tomm", "box_22cm", 1000, hold)
    reached = np.stack(held.commands)[11:15, 3:6]  # a step's `last_command` is the one before it
    np.testing.assert_allclose(reached, np.tile(hold.held_at, (4, 1)), atol=1e-6)
    np.testing.assert_allclose(np.stack(held.commands)[:11], np.stack(free.commands)[:11], atol=1e-6)  # same before
    assert np.abs(np.stack(free.commands)[11:15, 3:6] - hold.held_at).max() > 0.01  # the policy would have moved it
    assert np.stack(held.commands)[16, 4] < hold.held_at[1] - 0.01  # and does again after the hold
    assert len(row["touch_steps"]) == 2 and row["position_index"] in (0, 1, 2)


def test_the_command_writes_its_records(untrained_checkpoint, tmp_path):
    from lerobot_hdpl import cli

    out = tmp_path / "hold"
    # from step 0: an untrained policy (random weights, new each run) can end an episode early (its
    # hand into the force limit by step 3), so a later hold would sometimes never begin
    assert cli.main(["hold", "--policy", str(untrained_checkpoint), "--robot", "tomm", "--hand", "left",
                     "--from-step", "0", "--steps", "2", "--seeds", "1000", "1002", "--measured-point-weight", "0.3",
                     "--out", str(out)]) == 0
    result = json.loads((out / "hold.json").read_text())
    assert result["task"] == "box_22cm" and result["policy_overrides"] == {"measured_point_weight": 0.3}
    assert result["hold"] == {"hand": "left", "from_step": 0, "steps": 2, "push_to_touch": False}
    assert [r["seed"] for r in result["seeds"]] == [1000, 1002]
    assert all(len(r["held"]["held_at"]) == 3 and r["unheld"]["outcome"] for r in result["seeds"])
    table = (out / "hold.md").read_text()
    assert "| 1002 | 0 |" in table and "left hand held 2 steps from step 0" in table
    assert (out / "hold.png").stat().st_size > 1000
    with pytest.raises(SystemExit):
        cli.main(["hold", "--policy", str(untrained_checkpoint), "--robot", "tomm", "--hand", "both",
                  "--from-step", "1"])
    with pytest.raises(SystemExit, match=r"hold: measured_point_weight must be in \[0, 1\].*got -1"):
        cli.main(["hold", "--policy", str(untrained_checkpoint), "--robot", "tomm", "--hand", "left",
                  "--from-step", "0", "--measured-point-weight", "-1", "--out", str(out)])


def test_in_closed_loop_a_pushed_hand_meets_its_face_where_it_would_not_have_closed():
    """The guarded demonstrator's commands, its right hand's y frozen from step 25 so that it does not
    close by itself: pushed from there, the palm reads contact, where the sim's geometry puts it."""
    import gymnasium as gym

    from lerobot_hdpl.experiments.closed_loop import GYM_IDS

    def run(push):
        env = gym.make(GYM_IDS["tomm"], task="box_22cm", guarded_close=True, ease_grip=True)
        obs, _ = env.reset(seed=1002)  # right of centre
        sim, frozen_y, gap_at_touch = env.unwrapped, None, None
        for step in range(70):
            command = np.asarray(sim.expert_action(), dtype=np.float32).copy()
            frozen_y = command[4] if step == 25 else frozen_y
            if step >= 25:
                command[4] = frozen_y
            if push is not None:
                command = push(command, obs, step)
                if push.touched_at == step:
                    gap_at_touch = float(sim.face_gaps_m[1])
            obs, *_ = env.step(command)
        gap_at_end = float(sim.face_gaps_m[1])
        env.close()
        return gap_at_touch, gap_at_end

    _, frozen_gap = run(None)
    push = HandPush.for_hand("right", list(TOMM.action_names), list(TOMM.state_names), from_step=25, steps=3)
    gap_at_touch, _ = run(push)
    assert frozen_gap > 0.02  # left alone, the frozen hand stays out
    assert push.touched_at is not None and push.touched_at > 25
    assert abs(gap_at_touch) < 0.005  # the palm's sensor and the sim's face agree

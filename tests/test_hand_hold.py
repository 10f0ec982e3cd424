"""`lerobot-hdpl hold` (experiments/hand_hold.py): which commands a hold replaces, with what, and
the command's records from a checkpoint."""

import json

import numpy as np
import pytest

from lerobot_hdpl.envs import ENVS
from lerobot_hdpl.experiments.hand_hold import HandHold, held_episode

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


@pytest.fixture(scope="module")
def untrained_checkpoint(tmp_path_factory, untrained_tomm_checkpoint):
    return untrained_tomm_checkpoint(tmp_path_factory.mktemp("hold"))[0]


def test_in_closed_loop_the_sim_gets_the_held_position(untrained_checkpoint):
    from lerobot_hdpl.experiments.closed_loop import load_policy

    policy, pre, untrained_post = load_policy(untrained_checkpoint)

    def closing(post):
        """The untrained policy's commands, its right hand sent 5 mm further inward (-y) each step:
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
    assert cli.main(["hold", "--policy", str(untrained_checkpoint), "--robot", "tomm", "--hand", "left",
                     "--from-step", "20", "--steps", "2", "--seeds", "1000", "1002", "--out", str(out)]) == 0
    result = json.loads((out / "hold.json").read_text())
    assert result["task"] == "box_22cm" and result["hold"] == {"hand": "left", "from_step": 20, "steps": 2}
    assert [r["seed"] for r in result["seeds"]] == [1000, 1002]
    assert all(len(r["held"]["held_at"]) == 3 and r["unheld"]["outcome"] for r in result["seeds"])
    table = (out / "hold.md").read_text()
    assert "| 1002 | 0 |" in table and "left hand held 2 steps from step 20" in table
    assert (out / "hold.png").stat().st_size > 1000
    with pytest.raises(SystemExit):
        cli.main(["hold", "--policy", str(untrained_checkpoint), "--robot", "tomm", "--hand", "both",
                  "--from-step", "1"])

"""Teleoperators: key mapping, scripted demonstrator, and the device configs' clear errors."""

from __future__ import annotations

import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401
from lerobot.teleoperators.utils import make_teleoperator_from_config
from lerobot_hdpl.robots import names
from lerobot_hdpl.teleoperators import (
    BimanualKeyboardConfig,
    BimanualScriptedConfig,
    LeadThroughConfig,
    ViveConfig,
)
from lerobot_hdpl.teleoperators.bimanual_keyboard.bimanual_keyboard import KeyboardState, apply_keys
from lerobot_hdpl.teleoperators.vive.vive import clutched_hand_target


def test_types_resolve_to_their_classes():
    expected = [
        (BimanualKeyboardConfig(), "BimanualKeyboard"),
        (BimanualScriptedConfig(), "BimanualScripted"),
        (LeadThroughConfig(), "LeadThrough"),
        (ViveConfig(), "Vive"),
    ]
    for config, cls_name in expected:
        assert type(make_teleoperator_from_config(config)).__name__ == cls_name


TOMM_START = np.array([0.4, 0.3, 0.9, 0.4, -0.3, 0.9])


def test_keyboard_tomm_moves_selected_hands_and_squeezes():
    cfg = BimanualKeyboardConfig(step_m=0.01)
    state = KeyboardState()
    q = apply_keys("tomm", TOMM_START, ["w"], state, cfg)  # both hands forward
    np.testing.assert_allclose(q - TOMM_START, [0.01, 0, 0, 0.01, 0, 0])
    q = apply_keys("tomm", q, ["1", "i"], state, cfg)  # left only, up
    np.testing.assert_allclose(q - TOMM_START, [0.01, 0, 0.01, 0.01, 0, 0])
    q = apply_keys("tomm", q, ["3", "g"], state, cfg)  # both, squeeze: hands move toward each other
    assert q[1] < 0.3 and q[4] > -0.3
    assert (q[1] - q[4]) == pytest.approx(0.6 - 0.02)
    q2 = apply_keys("tomm", q, ["h"], state, cfg)  # release
    assert (q2[1] - q2[4]) == pytest.approx(0.6)


def test_keyboard_airec_selects_joints():
    cfg = BimanualKeyboardConfig(step_rad=0.1, squeeze_joint=2)
    state = KeyboardState()
    q0 = np.zeros(12)
    q = apply_keys("airec", q0, ["2", "d", "w"], state, cfg)  # right arm, joint 2, +
    assert q[7] == pytest.approx(0.1) and np.count_nonzero(q) == 1
    q = apply_keys("airec", q0, ["3", "g"], KeyboardState(), cfg)  # squeeze: joint 2 of both mirrored arms
    assert q[1] == pytest.approx(-0.1) and q[7] == pytest.approx(-0.1)


def test_keyboard_squeeze_brings_the_airec_hands_together():
    import gymnasium as gym

    env = gym.make("lerobot_hdpl/AirecBoxLift-v0", task="fabric")
    sim = env.unwrapped
    obs, _ = env.reset(seed=0)
    q = np.concatenate([obs["agent_pos"][0:6], obs["agent_pos"][14:20]])

    def hand_gap():
        left, right = (sim.data.site_xpos[sim.model.site(f"{s}_palm_site").id] for s in ("left", "right"))
        return float(np.linalg.norm(left - right))

    gap_before = hand_gap()
    state, cfg = KeyboardState(), BimanualKeyboardConfig(step_rad=0.05)
    for _ in range(5):
        q = apply_keys("airec", q, ["3", "g"], state, cfg)
        env.step(q.astype(np.float32))
    assert hand_gap() < gap_before - 0.1


def test_keyboard_without_a_backend_fails_clearly(monkeypatch):
    import sys

    monkeypatch.setattr(sys.stdin, "isatty", lambda: False, raising=False)
    teleop = make_teleoperator_from_config(BimanualKeyboardConfig())
    with pytest.raises(ConnectionError, match="no keyboard backend.*bimanual_scripted"):
        teleop.connect()
    assert not teleop.is_connected


def test_keyboard_config_validation():
    with pytest.raises(ValueError, match="backend"):
        BimanualKeyboardConfig(backend="joystick")


def test_scripted_without_a_sim_robot_fails_clearly():
    teleop = make_teleoperator_from_config(BimanualScriptedConfig(family="tomm"))
    assert list(teleop.action_features) == names.TOMM_ACTION_NAMES
    teleop.connect()
    with pytest.raises(LookupError, match="no connected sim robot"):
        teleop.get_action()


def test_vive_clutch_maps_steamvr_axes_to_the_robot():
    hand0 = np.array([0.4, 0.3, 0.9])
    # controller moved 10 cm up (SteamVR +y) and 5 cm away from the operator (SteamVR -z)
    target = clutched_hand_target(hand0, [0, 1.0, 0], [0, 1.1, -0.05], scale=2.0)
    np.testing.assert_allclose(target, hand0 + 2.0 * np.array([0.05, 0.0, 0.1]))


def test_vive_without_openvr_fails_clearly():
    teleop = make_teleoperator_from_config(ViveConfig())
    try:
        import openvr  # noqa: F401
    except ImportError:
        with pytest.raises(ImportError, match=r"openvr.*lerobot_policy_hdpl\[vive\]"):
            teleop.connect()
    else:  # openvr present but no SteamVR session here
        with pytest.raises(ConnectionError):
            teleop.connect()


def test_lead_through_without_ros2_fails_clearly():
    teleop = make_teleoperator_from_config(LeadThroughConfig())
    assert list(teleop.action_features) == names.AIREC_ACTION_NAMES
    with pytest.raises(ImportError, match=r"rclpy[\s\S]*/airec_leader/left/joint_states"):
        teleop.connect()
    with pytest.raises(ValueError, match="12"):
        LeadThroughConfig(joint_offsets=[0.0])

"""The real robots' shared control logic and configs, without hardware (fake transport)."""

from __future__ import annotations

import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401  (registers the robot types)
from lerobot.robots.utils import make_robot_from_config
from lerobot_hdpl.control import interpolation_waypoints
from lerobot_hdpl.robots import AirecConfig, TommConfig, names
from lerobot_hdpl.robots.low_level import ForceLimitExceeded, InterpolatingController


class FakeTransport:
    def __init__(self, n_hands: int = 2):
        self.sent: list[np.ndarray] = []
        self.forces = np.zeros(n_hands)

    def send_command(self, q):
        self.sent.append(np.asarray(q, dtype=float).copy())

    def read_hand_forces(self):
        return self.forces


class FakeClock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t

    def sleep(self, dt):
        self.t += dt


def make_controller(transport=None, force_limit=10.0):
    clock = FakeClock()
    transport = transport or FakeTransport()
    ctrl = InterpolatingController(
        transport, lower=[-1.0, -1.0], upper=[1.0, 1.0], force_limit_n=force_limit, clock=clock, sleep=clock.sleep
    )
    return ctrl, transport, clock


def test_eq3_ticks_between_two_10hz_targets():
    """Eq. 3: q(t) = q0 + (q1 - q0) min(1, max(0, t / 0.1)), sampled by the 50 Hz loop."""
    ctrl, transport, clock = make_controller()
    ctrl.initialize([0.0, 0.0])
    ctrl.set_target([0.5, -0.5])
    for _ in range(6):  # 0, 20, ... 100 ms after the target arrived
        ctrl.tick()
        clock.sleep(0.02)
    sent = np.stack(transport.sent)
    expected = np.stack([np.array([0.5, -0.5]) * min(1.0, k * 0.02 / 0.1) for k in range(6)])
    np.testing.assert_allclose(sent, expected, atol=1e-12)
    ctrl.tick()  # after one period the target is held
    np.testing.assert_allclose(transport.sent[-1], [0.5, -0.5])


def test_execute_sends_the_shared_waypoints():
    ctrl, transport, _ = make_controller()
    ctrl.initialize([0.1, 0.2])
    ctrl.execute([0.3, -0.2])
    np.testing.assert_allclose(np.stack(transport.sent), interpolation_waypoints([0.1, 0.2], [0.3, -0.2]))
    assert len(transport.sent) == 5  # 50 Hz x 0.1 s


def test_early_target_starts_from_the_present_command():
    ctrl, transport, clock = make_controller()
    ctrl.initialize([0.0, 0.0])
    ctrl.set_target([1.0, 0.0])
    clock.sleep(0.05)  # halfway
    ctrl.set_target([0.0, 0.0])
    np.testing.assert_allclose(ctrl.tick(), [0.5, 0.0])  # no jump


def test_targets_are_clamped_to_the_limits():
    ctrl, transport, clock = make_controller()
    ctrl.initialize([0.0, 0.0])
    assert np.allclose(ctrl.set_target([3.0, -7.0]), [1.0, -1.0])
    clock.sleep(0.2)
    np.testing.assert_allclose(ctrl.tick(), [1.0, -1.0])
    assert ctrl.clamped_count == 1
    with pytest.raises(ValueError, match="non-finite"):
        ctrl.set_target([np.nan, 0.0])
    with pytest.raises(ValueError, match="shape"):
        ctrl.set_target([0.0, 0.0, 0.0])


def test_force_limit_stops_and_refuses_until_cleared():
    ctrl, transport, clock = make_controller(force_limit=10.0)
    ctrl.initialize([0.0, 0.0])
    ctrl.set_target([0.4, 0.0])
    ctrl.tick()
    n_before = len(transport.sent)
    transport.forces = np.array([2.0, 12.5])  # right hand squeezes too hard
    assert ctrl.tick() is None
    assert len(transport.sent) == n_before  # nothing sent after the stop
    with pytest.raises(ForceLimitExceeded, match="right hand force 12.5 N"):
        ctrl.set_target([0.0, 0.0])
    transport.forces = np.array([0.0, 0.0])
    assert ctrl.tick() is None  # still stopped even with the force gone
    assert len(transport.sent) == n_before
    ctrl.clear_force_stop()
    ctrl.set_target([0.0, 0.0])
    assert ctrl.tick() is not None


def test_clear_force_stop_refused_while_force_high():
    ctrl, transport, _ = make_controller(force_limit=5.0)
    ctrl.initialize([0.0, 0.0])
    transport.forces = np.array([6.0, 0.0])
    ctrl.tick()
    with pytest.raises(ForceLimitExceeded, match="still over"):
        ctrl.clear_force_stop()


def test_background_thread_sends_at_50hz():
    import time

    transport = FakeTransport()
    ctrl = InterpolatingController(transport, [-1, -1], [1, 1], force_limit_n=10.0)
    ctrl.initialize([0.0, 0.0])
    ctrl.start()
    ctrl.set_target([0.2, 0.2])
    time.sleep(0.3)
    ctrl.stop()
    assert 8 <= len(transport.sent) <= 20  # about 15 in 0.3 s on a loaded machine
    np.testing.assert_allclose(transport.sent[-1], [0.2, 0.2])


@pytest.mark.parametrize("config_cls, name", [(TommConfig, "tomm"), (AirecConfig, "airec")])
def test_real_robot_features_and_clear_connect_error(config_cls, name):
    robot = make_robot_from_config(config_cls(id="test"))
    assert robot.name == name
    state_names, action_names = names.ROBOT_NAMES[name]
    assert [k for k, v in robot.observation_features.items() if v is float] == state_names
    assert robot.observation_features["left"] == (64, 64, 3)
    assert list(robot.action_features) == action_names
    with pytest.raises(ImportError, match=r"rclpy[\s\S]*/head_camera/image_raw"):
        robot.connect()
    assert not robot.is_connected


def test_real_config_validation():
    with pytest.raises(ValueError, match="workspace_min"):
        TommConfig(workspace_min=[1.0, 0.0, 0.0], workspace_max=[0.0, 1.0, 1.0])
    with pytest.raises(ValueError, match="joint_min"):
        AirecConfig(joint_min=[0.0] * 5)
    with pytest.raises(ValueError, match=r"\[x, y, w, h\]"):
        TommConfig(left_crop=[0, 0, 10])


class FakeBridge:
    """Stands in for Ros2Bridge: the latest messages, and what was published."""

    def __init__(self, latest):
        self.latest = latest
        self.published = []
        from types import SimpleNamespace

        self.message_classes = {
            "left_command": lambda: SimpleNamespace(point=SimpleNamespace(x=0, y=0, z=0)),
            "right_command": lambda: SimpleNamespace(point=SimpleNamespace(x=0, y=0, z=0)),
        }

    def wait_for_messages(self, timeout_s):
        pass

    def get(self, role):
        return self.latest[role]

    def publish(self, role, msg):
        self.published.append((role, msg))

    def shutdown(self):
        pass


def _tomm_messages(force=0.0):
    from types import SimpleNamespace as NS

    def pose(x, y, z):
        return NS(pose=NS(position=NS(x=x, y=y, z=z)))

    image = NS(height=48, width=96, step=96 * 3, encoding="rgb8", data=np.zeros(48 * 96 * 3, np.uint8).tobytes())
    return {
        "left_pose": pose(0.5, 0.2, 0.1),
        "right_pose": pose(0.5, -0.2, 0.1),
        "left_skin": NS(data=[force, 0.05]),
        "right_skin": NS(data=[0.0, 0.05]),
        "head_camera": image,
    }


def test_tomm_with_a_fake_bridge_observes_clamps_and_force_stops():
    robot = make_robot_from_config(TommConfig(id="fake", workspace_max=[0.9, 0.6, 0.3]))
    bridge = FakeBridge(_tomm_messages())
    robot._make_bridge = lambda: bridge
    robot.connect()
    try:
        obs = robot.get_observation()
        assert obs["left_hand_y"] == pytest.approx(0.2) and obs["left"].shape == (64, 64, 3)
        sent = robot.send_action({n: 0.5 for n in names.TOMM_ACTION_NAMES})
        assert sent["left_hand_z"] == pytest.approx(0.3)  # clamped to workspace_max z
        bridge.latest["left_skin"].data = [99.0, 0.0]
        robot.controller.tick()
        with pytest.raises(ForceLimitExceeded, match="left hand force 99.0 N"):
            robot.send_action({n: 0.5 for n in names.TOMM_ACTION_NAMES})
    finally:
        robot.disconnect()


def test_airec_with_a_fake_bridge_reads_fingertips_and_clamps_joints():
    from types import SimpleNamespace as NS

    image = NS(height=32, width=64, step=64 * 3, encoding="bgr8", data=np.zeros(32 * 64 * 3, np.uint8).tobytes())
    latest = {
        "left_joints": NS(position=[0.1] * 7), "right_joints": NS(position=[-0.1] * 7),
        "left_fingertips": NS(data=[0.5] * 8), "right_fingertips": NS(data=[0.2] * 8),
        "head_camera": image,
    }
    bridge = FakeBridge(latest)
    bridge.message_classes = {"left_command": lambda: NS(data=[]), "right_command": lambda: NS(data=[])}
    robot = make_robot_from_config(AirecConfig(id="fake", joint_max=[1.0] * 6, force_limit_n=3.0))
    robot._make_bridge = lambda: bridge
    robot.connect()
    try:
        obs = robot.get_observation()
        assert obs["left_joint_6"] == pytest.approx(0.1) and obs["right_middle_force_4"] == pytest.approx(0.2)
        assert obs["right"].shape == (64, 64, 3)
        sent = robot.send_action({n: 2.0 for n in names.AIREC_ACTION_NAMES})
        assert all(v == pytest.approx(1.0) for v in sent.values())  # clamped to joint_max
        robot.controller.tick()
        role, msg = bridge.published[-1]
        assert role == "right_command" and len(msg.data) == 6
        latest["right_fingertips"].data = [0.2] * 7 + [3.5]  # one taxel over the limit
        robot.controller.tick()
        with pytest.raises(ForceLimitExceeded, match="right hand force 3.5 N"):
            robot.send_action({n: 0.0 for n in names.AIREC_ACTION_NAMES})
    finally:
        robot.disconnect()


def test_a_silent_topic_at_connect_shuts_the_bridge_down_and_leaves_the_robot_disconnected():
    class SilentBridge(FakeBridge):
        shut_down = False

        def wait_for_messages(self, timeout_s):
            raise ConnectionError(f"no message within {timeout_s:.1f} s on: {{'left_skin': '/tomm/left/skin'}}")

        def shutdown(self):
            self.shut_down = True

    bridge = SilentBridge(_tomm_messages())
    robot = make_robot_from_config(TommConfig(id="fake", connect_timeout_s=0.5))
    robot._make_bridge = lambda: bridge
    with pytest.raises(ConnectionError, match="no message within 0.5 s on: .*left_skin"):
        robot.connect()
    assert bridge.shut_down and not robot.is_connected
    assert bridge.published == []  # nothing was sent to the robot


def test_real_configs_reject_malformed_limits_and_crops():
    from lerobot_hdpl.robots import AirecConfig, TommConfig

    with pytest.raises(ValueError, match=r"workspace_min .* must be <= workspace_max"):
        TommConfig(workspace_min=[0.5, 0, 0], workspace_max=[0.4, 1, 1])
    with pytest.raises(ValueError, match=r"joint_max must be 6 joint limits"):
        AirecConfig(joint_max=[1.0] * 5)
    with pytest.raises(ValueError, match=r"left_crop must be \[x, y, w, h\]"):
        TommConfig(left_crop=[0, 0, 64])
    assert AirecConfig(right_crop=[]).right_crop is None  # empty: that half of the image

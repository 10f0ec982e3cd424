"""The sim robots as LeRobot robots, driven by stock LeRobot commands (console scripts)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401
from lerobot.robots.utils import make_robot_from_config
from lerobot.teleoperators.utils import make_teleoperator_from_config
from lerobot_hdpl.robots import AirecSimConfig, TommSimConfig, names, sim_registry
from lerobot_hdpl.teleoperators import BimanualKeyboardConfig, BimanualScriptedConfig

BIN = Path(sys.executable).parent


def _has_env(gym_id: str) -> bool:
    import gymnasium as gym

    import lerobot_hdpl.envs  # noqa: F401

    return gym_id in gym.registry


needs_airec = pytest.mark.skipif(not _has_env("lerobot_hdpl/AirecBoxLift-v0"), reason="AIREC sim not available yet")


@pytest.fixture
def tomm_robot():
    robot = make_robot_from_config(TommSimConfig(id="test_tomm", auto_reset=True))
    robot.connect()
    yield robot
    if robot.is_connected:
        robot.disconnect()


def test_features_before_connect():
    robot = make_robot_from_config(TommSimConfig(id="features"))
    assert not robot.is_connected
    obs = robot.observation_features
    assert [k for k, v in obs.items() if v is float] == names.TOMM_STATE_NAMES
    assert obs["left"] == obs["right"] == (64, 64, 3)
    assert list(robot.action_features) == names.TOMM_ACTION_NAMES
    airec = make_robot_from_config(AirecSimConfig(id="features"))
    assert len([k for k, v in airec.observation_features.items() if v is float]) == 28
    assert len(airec.action_features) == 12


def test_scripted_teleop_drives_the_sim_and_auto_resets(tomm_robot):
    teleop = make_teleoperator_from_config(BimanualScriptedConfig(robot_id="test_tomm"))
    teleop.connect()
    assert sim_registry.lookup("test_tomm") is tomm_robot
    obs = tomm_robot.get_observation()
    assert obs["left"].dtype == np.uint8 and obs["left"].shape == (64, 64, 3)
    for _ in range(180):
        sent = tomm_robot.send_action(teleop.get_action())
    assert set(sent) == set(names.TOMM_ACTION_NAMES)
    assert tomm_robot.final_info["outcome"] == "success"
    assert tomm_robot.episodes_started == 2 and tomm_robot.episode_steps == 0  # the next episode began
    teleop.disconnect()


def test_send_action_rejects_missing_names(tomm_robot):
    with pytest.raises(KeyError, match="missing"):
        tomm_robot.send_action({"left_hand_x": 0.0})


def test_keyboard_teleop_starts_from_the_hands(tomm_robot, monkeypatch):
    teleop = make_teleoperator_from_config(BimanualKeyboardConfig(robot_id="test_tomm", step_m=0.01))
    teleop.backend = "fake"  # as if a listener were running
    obs = tomm_robot.get_observation()
    teleop._on_press("w")
    action = teleop.get_action()
    assert action["left_hand_x"] == pytest.approx(obs["left_hand_x"] + 0.01)
    assert action["right_hand_x"] == pytest.approx(obs["right_hand_x"] + 0.01)
    tomm_robot.send_action(action)
    teleop._on_release("w")
    again = teleop.get_action()
    assert again["left_hand_x"] == pytest.approx(action["left_hand_x"])  # released: holds


def _run(cmd: list[str], tmp_path: Path, timeout: int = 240) -> subprocess.CompletedProcess:
    env = {**os.environ, "HF_LEROBOT_HOME": str(tmp_path / "home"), "HF_HUB_OFFLINE": "1"}
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return proc


def test_stock_lerobot_record_and_replay(tmp_path):
    """`lerobot-record --robot.type=tomm_sim --teleop.type=bimanual_scripted` -> stock reader -> replay."""
    from lerobot.datasets import LeRobotDataset

    root = tmp_path / "rec"
    _run([str(BIN / "lerobot-record"), "--robot.type=tomm_sim", "--robot.id=rec",
          "--teleop.type=bimanual_scripted", "--dataset.repo_id=test/tomm_record", f"--dataset.root={root}",
          "--dataset.num_episodes=2", "--dataset.episode_time_s=1.2", "--dataset.reset_time_s=0.3",
          "--dataset.fps=10", "--dataset.single_task=Lift the box with both hands",
          "--dataset.push_to_hub=false", "--dataset.video=false", "--play_sounds=false",
          "--dataset.no_stamp=true"], tmp_path)
    ds = LeRobotDataset("test/tomm_record", root=root)
    assert ds.num_episodes == 2 and ds.meta.robot_type == "tomm_sim"
    assert ds.features["observation.state"]["names"] == names.TOMM_STATE_NAMES
    assert ds.features["action"]["names"] == names.TOMM_ACTION_NAMES
    item = ds[0]
    assert item["observation.images.left"].shape == (3, 64, 64)
    assert item["task"] == "Lift the box with both hands"
    _run([str(BIN / "lerobot-replay"), "--robot.type=tomm_sim", "--robot.id=replay",
          "--dataset.repo_id=test/tomm_record", f"--dataset.root={root}", "--dataset.episode=1",
          "--dataset.fps=100", "--play_sounds=false"], tmp_path)


@needs_airec
def test_airec_sim_connects_and_steps():
    robot = make_robot_from_config(AirecSimConfig(id="test_airec"))
    robot.connect()
    try:
        teleop = make_teleoperator_from_config(BimanualScriptedConfig(robot_id="test_airec"))
        teleop.connect()
        for _ in range(5):
            robot.send_action(teleop.get_action())
        obs = robot.get_observation()
        assert set(names.AIREC_STATE_NAMES) <= set(obs)
    finally:
        robot.disconnect()


def test_stock_lerobot_teleoperate(tmp_path):
    proc = _run([str(BIN / "lerobot-teleoperate"), "--robot.type=tomm_sim", "--robot.id=tele",
                 "--teleop.type=bimanual_scripted", "--fps=10", "--teleop_time_s=1"], tmp_path)
    assert "TommSim connected" in proc.stdout + proc.stderr


@needs_airec
def test_stock_lerobot_record_airec(tmp_path):
    from lerobot.datasets import LeRobotDataset

    root = tmp_path / "rec_airec"
    _run([str(BIN / "lerobot-record"), "--robot.type=airec_sim", "--robot.id=rec_airec",
          "--teleop.type=bimanual_scripted", "--dataset.repo_id=test/airec_record", f"--dataset.root={root}",
          "--dataset.num_episodes=1", "--dataset.episode_time_s=1", "--dataset.fps=10",
          "--dataset.single_task=Lift the box", "--dataset.push_to_hub=false", "--play_sounds=false",
          "--dataset.no_stamp=true"], tmp_path)
    ds = LeRobotDataset("test/airec_record", root=root)
    assert ds.meta.robot_type == "airec_sim" and ds.meta.video_keys  # stock default: video
    assert ds.features["observation.state"]["names"] == names.AIREC_STATE_NAMES
    assert ds[0]["observation.images.right"].shape == (3, 64, 64)


def test_feature_suffix_for_lerobot_rollout():
    robot = make_robot_from_config(TommSimConfig(id="suffix", feature_suffix=".pos"))
    assert list(robot.action_features) == [n + ".pos" for n in names.TOMM_ACTION_NAMES]
    robot.connect()
    try:
        obs = robot.get_observation()
        assert set(n + ".pos" for n in names.TOMM_STATE_NAMES) <= set(obs)
        teleop = make_teleoperator_from_config(BimanualScriptedConfig(robot_id="suffix"))
        teleop.connect()
        action = teleop.get_action()
        assert set(action) == set(robot.action_features)
        plain = {n.removesuffix(".pos"): v for n, v in action.items()}  # plain names are accepted too
        assert robot.send_action(plain) == pytest.approx(action)
    finally:
        robot.disconnect()


def test_stock_lerobot_rollout_runs_a_policy_on_the_sim(tmp_path):
    """An (untrained) hierarchical_sarnn checkpoint made from a collect dataset, run by lerobot-rollout."""
    pytest.importorskip("lerobot_hdpl.policies.hierarchical_sarnn")
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.datasets import LeRobotDatasetMetadata
    from lerobot.policies.factory import make_policy, make_pre_post_processors

    from lerobot_hdpl.datasets import collect

    root = tmp_path / "ds"
    parser = __import__("argparse").ArgumentParser()
    collect.add_arguments(parser)
    assert collect.run(parser.parse_args(["--robot", "tomm", "--root", str(root), "--episodes", "1",
                                          "--storage", "png", "--no-progress"])) == 0
    meta = LeRobotDatasetMetadata(collect.default_repo_id("tomm"), root=root)
    cfg = PreTrainedConfig.get_choice_class("hierarchical_sarnn")(device="cpu")
    policy = make_policy(cfg, ds_meta=meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=meta.stats)
    ckpt = tmp_path / "policy"
    for part in (policy, pre, post):
        part.save_pretrained(ckpt)
    proc = _run([str(BIN / "lerobot-rollout"), "--strategy.type=base", f"--policy.path={ckpt}",
                 "--robot.type=tomm_sim", "--robot.id=rollout", "--robot.feature_suffix=.pos",
                 "--duration=1.5", "--fps=10", "--task=Lift the box", "--play_sounds=false", "--device=cpu"],
                tmp_path)
    assert "TommSim connected" in proc.stdout + proc.stderr


def test_send_action_returns_the_clamped_command(tomm_robot):
    far = {n: 10.0 for n in names.TOMM_ACTION_NAMES}
    sent = tomm_robot.send_action(far)
    high = tomm_robot.env.action_space.high
    assert list(sent.values()) == pytest.approx(high.tolist())
    assert tomm_robot.last_info["action_clamped"] is True

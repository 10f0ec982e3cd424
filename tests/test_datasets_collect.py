"""`lerobot-hdpl collect`: the paper's protocol as a LeRobotDataset, resume, bad input."""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401
from lerobot.datasets import LeRobotDataset
from lerobot_hdpl.datasets import collect
from lerobot_hdpl.robots import names

REPO = "hdpl/tomm_box_lift"


def _args(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    collect.add_arguments(parser)
    return parser.parse_args([*argv, "--no-progress"])


def _arrays(ds: LeRobotDataset, key: str) -> np.ndarray:
    values = np.stack([np.asarray(v) for v in ds.hf_dataset[key]])
    return values.reshape(len(values), -1)


@pytest.fixture(scope="module")
def tomm_two(tmp_path_factory) -> Path:
    """Two TOMM protocol episodes with the default storage."""
    root = tmp_path_factory.mktemp("collect") / "tomm"
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "2")) == 0
    return root


def _check_protocol_dataset(root: Path, family: str, n_episodes: int, repo_id: str) -> LeRobotDataset:
    protocol = collect.PROTOCOLS[family]
    ds = LeRobotDataset(repo_id, root=root)
    assert ds.meta.info["codebase_version"] == "v3.0"
    assert ds.meta.robot_type == protocol.robot_type and ds.fps == 10
    assert ds.num_episodes == n_episodes
    assert list(ds.meta.episodes["length"]) == [protocol.frames] * n_episodes
    state_names, action_names = names.ROBOT_NAMES[family]
    assert ds.features["observation.state"]["names"] == state_names
    assert ds.features["action"]["names"] == action_names
    for cam in ("left", "right"):
        assert tuple(ds.features[f"observation.images.{cam}"]["shape"]) == (64, 64, 3)
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    episodes = np.asarray(ds.hf_dataset["episode_index"])
    per_frame = {k: _arrays(ds, k)[:, 0] for k in collect.CONDITION_KEYS}
    for ep in record["episodes"][:n_episodes]:
        i = ep["episode_index"]
        mask = episodes == i
        cond = ep["condition"]
        assert ep["condition_index"] == i // 4 and cond["repetition"] == i % 4
        assert set(per_frame["condition.repetition"][mask]) == {cond["repetition"]}
        assert set(per_frame["condition.position_index"][mask]) == {cond["position_index"]}
        assert np.allclose(per_frame["condition.width_m"][mask], cond["width_m"])
        assert {record["objects"][j] for j in per_frame["condition.object_index"][mask]} == {cond["object"]}
        assert ep["outcome"] == "success"
    first = ds[0]
    assert first["observation.images.left"].shape == (3, 64, 64)
    assert first["observation.state"].shape == (len(state_names),)
    assert first["task"].startswith("Lift the ")
    return ds


def test_collect_writes_the_protocol_features(tomm_two):
    ds = _check_protocol_dataset(tomm_two, "tomm", 2, REPO)
    record = json.loads((tomm_two / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["objects"] == ["cardboard_26cm", "cardboard_32cm"]
    assert [e["seed"] for e in record["episodes"]] == [0, 1]
    card = (tomm_two / "README.md").read_text()
    assert "2 sizes x 3 positions x 4 demonstrations = 24 episodes" in card and "tomm_sim" in card
    assert not (tomm_two / collect.CHECKPOINT_DIR).exists()
    assert ds.meta.video_keys == (["observation.images.left", "observation.images.right"]
                                  if collect.DEFAULT_STORAGE == "video" else [])


def test_collect_is_deterministic_by_seed(tmp_path, tomm_two):
    a = tmp_path / "a"
    assert collect.run(_args("--robot", "tomm", "--root", str(a), "--episodes", "1", "--storage", "png")) == 0
    b = tmp_path / "b"
    assert collect.run(_args("--robot", "tomm", "--root", str(b), "--episodes", "1", "--seed", "5",
                             "--storage", "png")) == 0
    ref = LeRobotDataset(REPO, root=tomm_two, episodes=[0])
    da, db = LeRobotDataset(REPO, root=a), LeRobotDataset(REPO, root=b)
    for key in ("observation.state", "action"):
        np.testing.assert_array_equal(_arrays(da, key), _arrays(ref, key)[:180])  # same seed, other storage
        assert not np.array_equal(_arrays(da, key), _arrays(db, key))
    left_a = np.stack([da[i]["observation.images.left"].numpy() for i in (0, 90)])
    left_ref = np.stack([ref[i]["observation.images.left"].numpy() for i in (0, 90)])
    assert np.abs(left_a - left_ref).mean() < 0.05  # png is lossless, video close to it


def test_interrupted_run_keeps_finished_episodes_and_resumes(tmp_path, monkeypatch, tomm_two):
    from lerobot_hdpl.teleoperators.bimanual_scripted.bimanual_scripted import BimanualScripted

    root = tmp_path / "interrupted"
    original = BimanualScripted.get_action
    calls = {"n": 0}

    def flaky(self):
        calls["n"] += 1
        if calls["n"] == 180 + 40:  # 40 frames into the second episode
            raise KeyboardInterrupt
        return original(self)

    monkeypatch.setattr(BimanualScripted, "get_action", flaky)
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "2")) == 130
    partial = LeRobotDataset(REPO, root=root)  # stock reader: the finished episode is intact
    assert partial.num_episodes == 1 and partial.num_frames == 180
    monkeypatch.setattr(BimanualScripted, "get_action", original)
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "2")) == 0
    resumed = _check_protocol_dataset(root, "tomm", 2, REPO)
    ref = LeRobotDataset(REPO, root=tomm_two)
    for key in ("observation.state", "action", "episode_index", "frame_index", "index"):
        np.testing.assert_array_equal(_arrays(resumed, key) if key.startswith(("obs", "act")) else
                                      np.asarray(resumed.hf_dataset[key]),
                                      _arrays(ref, key) if key.startswith(("obs", "act")) else
                                      np.asarray(ref.hf_dataset[key]))


def test_hard_kill_recovers_to_the_last_finished_episode(tmp_path):
    root = tmp_path / "killed"
    sidecar = root / "meta" / collect.PROTOCOL_FILE
    cmd = [sys.executable, "-m", "lerobot_hdpl.datasets.collect", "--robot", "tomm", "--root", str(root),
           "--episodes", "3", "--storage", "png", "--checkpoint-every", "1", "--no-progress"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 180
    try:
        while time.time() < deadline:
            try:
                if len(json.loads(sidecar.read_text())["episodes"]) >= 1:
                    break
            except (OSError, ValueError, KeyError):
                pass
            time.sleep(0.05)
        time.sleep(0.7)  # somewhere inside the second episode
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.wait(timeout=30)
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "3", "--storage", "png")) == 0
    _check_protocol_dataset(root, "tomm", 3, REPO)


def test_existing_other_dataset_is_refused(tmp_path, capsys):
    root = tmp_path / "other"
    features = {"observation.state": {"dtype": "float32", "shape": (2,), "names": ["a", "b"]}}
    ds = LeRobotDataset.create("someone/other", fps=30, features=features, root=root, robot_type="so100_follower",
                               use_videos=False)
    ds.add_frame({"observation.state": np.zeros(2, np.float32), "task": "x"})
    ds.save_episode()
    ds.finalize()
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "1")) == 2
    err = capsys.readouterr().err
    assert "already holds a LeRobot dataset (robot_type 'so100_follower', 1 episodes)" in err
    (tmp_path / "junk").mkdir()
    (tmp_path / "junk" / "notes.txt").write_text("hello")
    assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "junk"), "--episodes", "1")) == 2
    assert "not empty (and is not a LeRobot dataset)" in capsys.readouterr().err


def test_resume_with_other_arguments_is_refused(tomm_two, capsys):
    from lerobot_hdpl.robots import sim_registry

    assert collect.run(_args("--robot", "tomm", "--root", str(tomm_two), "--seed", "3")) == 2
    assert "seed: folder has 0, this command asks for 3" in capsys.readouterr().err
    assert collect.run(_args("--robot", "airec", "--root", str(tomm_two), "--episodes", "1")) == 2
    assert not sim_registry.connected()  # the refused runs closed their sims


@pytest.mark.parametrize("repo_id", ["no_slash", "a/b/c", "me/bad--name", "me/", "me/with space"])
def test_malformed_repo_id(tmp_path, repo_id, capsys):
    root = tmp_path / "never"
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--repo-id", repo_id)) == 2
    assert "repo id" in capsys.readouterr().err
    assert not root.exists()


def test_episode_count_is_checked(tmp_path, capsys):
    assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "x"), "--episodes", "25")) == 2
    assert "--episodes must be 1..24" in capsys.readouterr().err


def test_dataset_features_must_match_the_robot(tomm_two):
    from lerobot.robots.utils import make_robot_from_config

    from lerobot_hdpl.datasets.validation import DatasetMismatch, check_dataset_for_robot, check_features_match
    from lerobot_hdpl.robots import AirecSimConfig, TommSimConfig

    meta = LeRobotDataset(REPO, root=tomm_two).meta
    check_dataset_for_robot(meta, make_robot_from_config(TommSimConfig(id="check")), fps=10)
    with pytest.raises(DatasetMismatch, match="recorded with robot 'tomm_sim', not 'airec_sim'"):
        check_dataset_for_robot(meta, make_robot_from_config(AirecSimConfig(id="check")))
    bad = {k: dict(v) for k, v in meta.features.items()}
    bad["observation.state"]["names"] = list(reversed(bad["observation.state"]["names"]))
    from lerobot_hdpl.datasets.validation import robot_dataset_features

    expected = robot_dataset_features(make_robot_from_config(TommSimConfig(id="check")), use_videos=True)
    with pytest.raises(DatasetMismatch, match=r"observation.state.names"):
        check_features_match(bad, expected, "here")


@pytest.mark.slow
@pytest.mark.parametrize("family, n", [("tomm", 24), ("airec", 48)])
def test_full_protocol(tmp_path, family, n):
    root = tmp_path / family
    assert collect.run(_args("--robot", family, "--root", str(root))) == 0
    ds = _check_protocol_dataset(root, family, n, f"lerobot_hdpl/{family}_box_lift")
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    conds = {(e["condition"]["object"], e["condition"]["position_index"]) for e in record["episodes"]}
    assert len(conds) == n // 4  # every object x position, 4 demonstrations each
    assert ds.num_frames == n * collect.PROTOCOLS[family].frames


def test_replaying_a_collected_episode_reproduces_its_states(tomm_two):
    """Same seed and condition + the recorded actions -> the recorded states (sim determinism)."""
    from lerobot.robots.utils import make_robot_from_config

    from lerobot_hdpl.robots import TommSimConfig

    record = json.loads((tomm_two / "meta" / collect.PROTOCOL_FILE).read_text())
    ep = record["episodes"][1]
    ds = LeRobotDataset(REPO, root=tomm_two, episodes=[1])
    states, actions = _arrays(ds, "observation.state"), _arrays(ds, "action")
    robot = make_robot_from_config(TommSimConfig(id="replay_check", seed=ep["seed"], auto_reset=False,
                                                 condition_index=ep["condition_index"],
                                                 repetition=ep["repetition"]))
    robot.connect()
    try:
        replayed = []
        for action in actions:
            obs = robot.get_observation()
            replayed.append([obs[n] for n in names.TOMM_STATE_NAMES])
            robot.send_action(dict(zip(names.TOMM_ACTION_NAMES, action.tolist(), strict=True)))
        np.testing.assert_allclose(np.asarray(replayed, np.float32), states, atol=1e-6)
        assert robot.last_info["outcome"] == "success"
    finally:
        robot.disconnect()


def test_a_failed_demonstration_is_retried_with_the_next_seed(tmp_path, monkeypatch):
    original = collect._record_episode
    attempts = []

    def first_attempt_fails(dataset, robot, teleop, plan, protocol, objects, seed, command_noise):
        result = original(dataset, robot, teleop, plan, protocol, objects, seed, command_noise)
        attempts.append(seed)
        if len(attempts) == 1:
            result["outcome"] = "fail"
        return result

    monkeypatch.setattr(collect, "_record_episode", first_attempt_fails)
    root = tmp_path / "retry"
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "1", "--storage", "png",
                             "--seed", "7")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert attempts == [7, 7 + collect.RETRY_SEED_STRIDE]
    assert record["episodes"][0]["seed"] == 7 + collect.RETRY_SEED_STRIDE and record["episodes"][0]["retries"] == 1
    ds = LeRobotDataset(REPO, root=root)
    assert ds.num_episodes == 1 and ds.num_frames == 180  # the failed attempt left nothing behind


def test_expert_holds_after_an_early_end():
    from lerobot.robots.utils import make_robot_from_config

    from lerobot_hdpl.robots import TommSimConfig

    robot = make_robot_from_config(TommSimConfig(id="early_end", auto_reset=False))
    robot.connect()
    try:
        robot.send_action(robot.expert_action())
        robot.episode_done = True  # as after a force error
        held = robot.expert_action()
        assert held == pytest.approx(dict(zip(names.TOMM_ACTION_NAMES, robot.last_command.tolist())))
    finally:
        robot.disconnect()


def test_stock_lerobot_dataset_viz_reads_a_collect_dataset(tomm_two, tmp_path):
    pytest.importorskip("rerun")  # LeRobot's `viz` extra (rerun-sdk)
    out = tmp_path / "viz"
    proc = subprocess.run([str(Path(sys.executable).parent / "lerobot-dataset-viz"), "--repo-id", REPO,
                           "--root", str(tomm_two), "--episode-index", "1", "--save", "1", "--output-dir", str(out),
                           "--num-workers", "0"], capture_output=True, text=True, timeout=240,
                          env={**os.environ, "HF_HUB_OFFLINE": "1"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    (rrd,) = out.glob("*.rrd")
    assert rrd.stat().st_size > 10_000


def test_extending_a_finished_run_is_checkpointed_again(tmp_path):
    root = tmp_path / "extend"
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "1", "--storage", "png")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert "checkpoint" not in record and not (root / collect.CHECKPOINT_DIR).exists()
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--episodes", "2", "--storage", "png")) == 0
    _check_protocol_dataset(root, "tomm", 2, REPO)


def test_command_noise_moves_the_arms_but_records_the_clean_commands(tmp_path, capsys):
    """DART demonstrations: the robot is sent noisy commands, the dataset keeps the demonstrator's."""
    plain, noisy = tmp_path / "plain", tmp_path / "noisy"
    common = ("--robot", "airec", "--episodes", "1", "--storage", "png", "--repo-id", "hdpl/airec_box_lift")
    assert collect.run(_args(*common, "--root", str(plain))) == 0
    assert collect.run(_args(*common, "--root", str(noisy), "--command-noise", "0.01")) == 0
    record = json.loads((noisy / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["command_noise"] == 0.01 and record["episodes"][0]["seed"] == 0  # not retried: same box (at 0.02 seed 0 lets go 2 cm up: a drop)
    a = LeRobotDataset("hdpl/airec_box_lift", root=plain)
    b = LeRobotDataset("hdpl/airec_box_lift", root=noisy)
    # The demonstrator's plan depends on the seed only, so the recorded commands are the plain ones.
    np.testing.assert_array_equal(_arrays(b, "action"), _arrays(a, "action"))
    joints = [i for i, n in enumerate(b.features["observation.state"]["names"]) if "_joint_" in n]  # not the touch
    moved = np.abs(_arrays(b, "observation.state")[:, joints] - _arrays(a, "observation.state")[:, joints])
    assert moved[0].max() == 0.0  # the noise starts at zero
    assert 0.02 < moved.max() < 0.3, moved.max()  # the arms went where the noisy commands sent them
    # Resuming the folder without the noise, or the plain one with it, is refused by name.
    assert collect.run(_args(*common, "--root", str(noisy), "--episodes", "2")) == 2
    assert "command_noise: folder has 0.01, this command asks for 0.0" in capsys.readouterr().err
    # A folder recorded before the option (no such field in its sidecar) counts as noise 0.
    plain_record = json.loads((plain / "meta" / collect.PROTOCOL_FILE).read_text())
    del plain_record["command_noise"]
    (plain / "meta" / collect.PROTOCOL_FILE).write_text(json.dumps(plain_record))
    assert collect.run(_args(*common, "--root", str(plain), "--command-noise", "0.01")) == 2
    assert "command_noise: folder has 0.0, this command asks for 0.01" in capsys.readouterr().err


@pytest.mark.parametrize("flag", ["--ease-grip", "--guarded-close", "--stay-after-release"])
def test_a_demonstrator_switch_is_recorded_and_a_resume_without_it_is_refused(tmp_path, capsys, flag):
    root = tmp_path / "switched"
    key = flag.removeprefix("--").replace("-", "_")
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png")
    assert collect.run(_args(*common, "--episodes", "1", flag)) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record[key] is True and record["episodes"][0]["outcome"] == "success"
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert f"{key}: folder has True, this command asks for False" in capsys.readouterr().err
    assert json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())["episodes"] == record["episodes"]


def test_stay_after_release_reaches_the_sim_through_the_robot_config(tmp_path, tomm_two):
    """The recorded episode keeps its hands by the box to the end; the one recorded without the flag
    (the same seed) ends back home, and the two agree until the hands open."""
    root = tmp_path / "staying"
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--storage", "png", "--episodes", "1",
                             "--stay-after-release")) == 0
    staying, home_bound = (_arrays(LeRobotDataset(REPO, root=r), "action")[:180] for r in (root, tomm_two))
    assert np.abs(home_bound[-1] - home_bound[0]).max() < 0.02
    assert np.abs(staying[-1] - staying[0]).max() > 0.1
    assert np.allclose(staying[:100], home_bound[:100])


def test_squeeze_by_force_on_airec_is_refused_before_anything_is_written(tmp_path, capsys):
    assert collect.run(_args("--robot", "airec", "--root", str(tmp_path / "a"), "--guarded-close",
                             "--squeeze-by-force")) == 2
    assert "--squeeze-by-force: only TOMM's guarded close hesitates" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()


def test_an_eased_grip_depth_is_recorded_and_checked(tmp_path, capsys):
    from lerobot_hdpl.envs.expert import EASED_GRIP_DEPTH_M

    # folders recorded before the flag existed eased to the demonstrator's own depth
    assert collect.RECORD_DEFAULTS["eased_grip_depth_m"] == EASED_GRIP_DEPTH_M
    root = tmp_path / "clear"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png", "--ease-grip")
    assert collect.run(_args(*common, "--episodes", "1", "--eased-grip-depth-mm", "-5")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["eased_grip_depth_m"] == -0.005 and record["episodes"][0]["outcome"] == "success"
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert "eased_grip_depth_m: folder has -0.005, this command asks for 0.003" in capsys.readouterr().err
    for bad, message in ((("--eased-grip-depth-mm", "-5"), "it needs --ease-grip"),
                         (("--ease-grip", "--eased-grip-depth-mm", "50"), "within -0.02..0.01 m"),
                         (("--ease-grip", "--eased-grip-depth-mm", "nan"), "within -0.02..0.01 m")):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), *bad)) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_a_squeeze_by_force_is_recorded_reaches_the_sim_and_is_checked(tmp_path, capsys):
    root = tmp_path / "by_force"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png", "--guarded-close", "--ease-grip")
    assert collect.run(_args(*common, "--episodes", "1", "--squeeze-by-force")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["squeeze_by_force"] is True and record["episodes"][0]["outcome"] == "success"
    by_depth = tmp_path / "by_depth"
    assert collect.run(_args("--robot", "tomm", "--root", str(by_depth), "--storage", "png", "--guarded-close",
                             "--ease-grip", "--episodes", "1")) == 0
    assert json.loads((by_depth / "meta" / collect.PROTOCOL_FILE).read_text())["squeeze_by_force"] is False
    # the same episode: the same reach and close, other commands once the squeeze follows the force
    forced, planned = (_arrays(LeRobotDataset(REPO, root=r), "action") for r in (root, by_depth))
    assert np.allclose(forced[:40], planned[:40]) and not np.allclose(forced, planned, atol=1e-3)
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert "squeeze_by_force: folder has True, this command asks for False" in capsys.readouterr().err
    assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), "--squeeze-by-force")) == 2
    refusal = "--squeeze-by-force presses from the guarded close's touch: it needs --guarded-close"
    assert refusal in capsys.readouterr().err
    assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_squeeze_overpresses_are_recorded_sent_only_and_checked(tmp_path, capsys):
    """`--squeeze-overpress-mm`: the protocol records it, the sim is pushed (the states differ from
    the plain squeeze by force's), the dataset keeps the regulator's commands, and a resume with
    another value, a value out of range or one without --squeeze-by-force is refused."""
    root, plain = tmp_path / "pushed", tmp_path / "plain"
    common = ("--robot", "tomm", "--storage", "png", "--guarded-close", "--ease-grip", "--squeeze-by-force",
              "--episodes", "1")
    assert collect.run(_args("--root", str(root), *common, "--squeeze-overpress-mm", "15")) == 0
    assert collect.run(_args("--root", str(plain), *common)) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["squeeze_overpress_m"] == 0.015 and record["episodes"][0]["outcome"] == "success"
    assert json.loads((plain / "meta" / collect.PROTOCOL_FILE).read_text())["squeeze_overpress_m"] == 0.0
    pushed, unpushed = (LeRobotDataset(REPO, root=r) for r in (root, plain))
    states = [_arrays(d, "observation.state") for d in (pushed, unpushed)]
    actions = [_arrays(d, "action") for d in (pushed, unpushed)]
    assert np.allclose(states[0][:40], states[1][:40]) and np.allclose(actions[0][:40], actions[1][:40])
    assert states[0][:, [3, 8]].max() > states[1][:, [3, 8]].max() + 2.0  # the sim was pushed harder
    # recorded: the regulator's commands, as the demonstrator alone records them with the pushes sent
    from lerobot_hdpl.envs.rollout import run_expert_episode
    from lerobot_hdpl.envs.tomm import TommBoxLiftEnv

    episode = record["episodes"][0]
    env = TommBoxLiftEnv(task="taught", guarded_close=True, ease_grip=True, squeeze_by_force=True,
                         squeeze_overpress_m=0.015, render_mode=None)
    alone = run_expert_episode(env, seed=episode["seed"], options={"condition_index": episode["condition_index"],
                                                                    "repetition": episode["repetition"]})
    pushes = np.array([env.expert.overpress(t) for t in range(len(alone.actions))])
    env.close()
    assert np.abs(pushes).max() > 0.0074
    np.testing.assert_allclose(actions[0][: len(alone.actions)], np.asarray(alone.actions), atol=1e-5)
    assert collect.run(_args("--root", str(root), *common[:-1], "2")) == 2
    assert "squeeze_overpress_m: folder has 0.015, this command asks for 0.0" in capsys.readouterr().err
    for bad, message in ((("--guarded-close", "--squeeze-overpress-mm", "10"), "it needs --squeeze-by-force"),
                         (("--guarded-close", "--squeeze-by-force", "--squeeze-overpress-mm", "25"), "within 0..0.02 m"),
                         (("--guarded-close", "--squeeze-by-force", "--squeeze-overpress-mm", "nan"), "within")):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), *bad)) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


@pytest.mark.parametrize("bad", ["-0.01", "nan", "inf"])
def test_a_command_noise_that_is_not_a_finite_non_negative_number_is_refused(tmp_path, bad, capsys):
    assert collect.run(_args("--robot", "airec", "--root", str(tmp_path / "d"), "--command-noise", bad)) == 2
    assert f"--command-noise must be a finite number >= 0, got {float(bad)}" in capsys.readouterr().err
    assert not (tmp_path / "d").exists()  # nothing was recorded


def test_a_close_hesitation_is_recorded_reaches_the_sim_and_is_checked(tmp_path, capsys):
    root = tmp_path / "hesitant"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png", "--guarded-close")
    assert collect.run(_args(*common, "--episodes", "1", "--close-hesitation-steps", "10")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["close_hesitation_steps"] == 10.0 and record["episodes"][0]["outcome"] == "success"
    # the same first episode closing without pauses: other commands once the close begins
    steady = tmp_path / "steady"
    assert collect.run(_args("--robot", "tomm", "--root", str(steady), "--storage", "png", "--guarded-close",
                             "--episodes", "1")) == 0
    assert not np.allclose(_arrays(LeRobotDataset(REPO, root=root), "action"),
                           _arrays(LeRobotDataset(REPO, root=steady), "action"), atol=1e-3)
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert "close_hesitation_steps: folder has 10.0, this command asks for 0.0" in capsys.readouterr().err
    for bad, message in ((["--guarded-close", "--close-hesitation-steps", "12"],
                          "--close-hesitation-steps: close_hesitation_steps must be within 0..10 steps, got 12.0"),
                         (["--close-hesitation-steps", "4"], "--close-hesitation-steps pauses the guarded close: "
                                                             "it needs --guarded-close")):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), *bad)) == 2
        assert message in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_more_demonstrations_per_condition_are_planned_recorded_and_checked(tmp_path, capsys):
    # folders recorded before the flag existed hold the paper's 4 per condition
    assert collect.RECORD_DEFAULTS["demos_per_condition"] == collect.PROTOCOLS["tomm"].demos_per_condition == 4
    root = tmp_path / "twice"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png", "--demos-per-condition", "2")
    assert collect.run(_args(*common, "--episodes", "3")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["demos_per_condition"] == 2 and record["episodes_planned"] == 12
    # two of each condition: the third episode is the second condition's first
    assert [(e["condition_index"], e["repetition"]) for e in record["episodes"]] == [(0, 0), (0, 1), (1, 0)]
    ds = LeRobotDataset(REPO, root=root)
    episodes = np.asarray(ds.hf_dataset["episode_index"])
    repetitions = _arrays(ds, "condition.repetition")[:, 0]
    widths = _arrays(ds, "condition.width_m")[:, 0]
    assert [int(repetitions[episodes == i][0]) for i in range(3)] == [0, 1, 0]
    # the sim was reset to those conditions: the 26 cm box twice, then the 32 cm one at the same mark
    assert [round(float(widths[episodes == i][0]), 2) for i in range(3)] == [0.26, 0.26, 0.32]
    assert "2 demonstrations per condition, 12 episodes (the paper: 4, 24)" in (root / "README.md").read_text()
    # a resume asking for the paper's count is refused, naming the field; so is a 13th episode of 12
    assert collect.run(_args("--robot", "tomm", "--root", str(root), "--storage", "png", "--episodes", "4")) == 2
    assert "demos_per_condition: folder has 2, this command asks for 4" in capsys.readouterr().err
    assert collect.run(_args(*common, "--episodes", "13")) == 2
    assert "--episodes must be 1..12" in capsys.readouterr().err
    for bad in ("0", "41"):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), "--demos-per-condition", bad)) == 2
        assert f"--demos-per-condition must be 1..40, got {bad}" in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_a_squeeze_depth_is_recorded_reaches_the_sim_and_is_checked(tmp_path, tomm_two, capsys):
    # folders recorded before the flag existed squeezed with the demonstrator's own range
    assert collect.RECORD_DEFAULTS["squeeze_depth_m"] is None
    root = tmp_path / "light"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png")
    assert collect.run(_args(*common, "--episodes", "1", "--squeeze-depth-mm", "8", "10")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["squeeze_depth_m"] == [0.008, 0.01]
    light = record["episodes"][0]
    plain = json.loads((tomm_two / "meta" / collect.PROTOCOL_FILE).read_text())["episodes"][0]
    assert (light["seed"], light["condition"]) == (plain["seed"], plain["condition"])
    # the same episode squeezed 8-10 mm instead of 14-24: still lifted, with a lighter grip
    assert light["outcome"] == "success" and light["max_force_n"] < 0.8 * plain["max_force_n"]
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert "squeeze_depth_m: folder has [0.008, 0.01], this command asks for None" in capsys.readouterr().err
    for bad in (("10", "8"), ("-1", "5"), ("8", "70")):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), "--squeeze-depth-mm", *bad)) == 2
        assert "--squeeze-depth-mm (LOW HIGH in mm): squeeze_depth_m must satisfy 0 <= low <= high" in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_a_placement_jitter_is_recorded_reaches_the_sim_and_is_checked(tmp_path, capsys):
    from lerobot_hdpl.envs.box_lift import DEFAULT_POSITION_JITTER_M

    # folders recorded before the flag existed placed the box with the env's own noise
    assert collect.RECORD_DEFAULTS["placement_jitter_m"] == DEFAULT_POSITION_JITTER_M
    root = tmp_path / "wide"
    common = ("--robot", "tomm", "--root", str(root), "--storage", "png")
    assert collect.run(_args(*common, "--episodes", "1", "--placement-jitter-mm", "25")) == 0
    record = json.loads((root / "meta" / collect.PROTOCOL_FILE).read_text())
    assert record["placement_jitter_m"] == 0.025 and record["episodes"][0]["outcome"] == "success"
    # the same first episode placed with the default noise: another box position, other states
    plain = tmp_path / "plain"
    assert collect.run(_args("--robot", "tomm", "--root", str(plain), "--storage", "png", "--episodes", "1")) == 0
    wide_states = _arrays(LeRobotDataset(REPO, root=root), "observation.state")
    plain_states = _arrays(LeRobotDataset(REPO, root=plain), "observation.state")
    assert not np.allclose(wide_states, plain_states, atol=1e-3)
    assert collect.run(_args(*common, "--episodes", "2")) == 2
    assert "placement_jitter_m: folder has 0.025, this command asks for 0.005" in capsys.readouterr().err
    for bad in ("-1", "60", "nan"):
        assert collect.run(_args("--robot", "tomm", "--root", str(tmp_path / "bad"), "--placement-jitter-mm", bad)) == 2
        assert "--placement-jitter-mm: position_jitter_m must be within 0..0.05 m" in capsys.readouterr().err
        assert not (tmp_path / "bad").exists()  # refused before anything was recorded


def test_the_protocol_record_of_default_flags_is_the_record_defaults():
    # a field the record writes but RECORD_DEFAULTS lacks would make every older folder refuse a resume
    record = collect.demonstrator_record(dict(collect.DEMONSTRATION_DEFAULTS))
    assert set(record) <= set(collect.RECORD_DEFAULTS)
    assert record == {name: collect.RECORD_DEFAULTS[name] for name in record}
    asked = collect.demonstrator_record({**collect.DEMONSTRATION_DEFAULTS, "placement_jitter_mm": 15.0,
                                         "squeeze_depth_mm": [30.0, 40.0], "command_noise": 0.02})
    assert asked["placement_jitter_m"] == 0.015 and asked["squeeze_depth_m"] == [0.03, 0.04]
    assert asked["command_noise"] == 0.02 and "position_jitter_m" not in asked

"""The Hub: what a push would upload (checked at huggingface_hub's client boundary) and an
offline pull from a prepared Hub cache with stock `LeRobotDataset(repo_id)`."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
import yaml

import lerobot_hdpl  # noqa: F401
from lerobot.datasets import LeRobotDataset
from lerobot_hdpl.datasets import collect, hub

REPO = "me/tomm_box_lift"


@pytest.fixture(scope="module")
def tomm_dataset(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("hub") / "tomm"
    parser = argparse.ArgumentParser()
    collect.add_arguments(parser)
    args = parser.parse_args(["--robot", "tomm", "--root", str(root), "--repo-id", REPO, "--episodes", "2",
                              "--no-progress"])
    assert collect.run(args) == 0
    return root


def _front_matter(card_text: str) -> dict:
    return yaml.safe_load(card_text.split("---")[1])


def test_card_states_protocol_tags_and_robot_type(tomm_dataset):
    text = (tomm_dataset / "README.md").read_text()
    meta = _front_matter(text)
    assert {"LeRobot", "lerobot-hdpl", "bimanual", "tomm", "tomm_sim"} <= set(meta["tags"])
    assert meta["task_categories"] == ["robotics"] and meta["license"] == "apache-2.0"
    assert "2 sizes x 3 positions x 4 demonstrations = 24 episodes" in text
    assert "10 Hz, 18 s, 180 frames per episode" in text
    assert '"robot_type": "tomm_sim"' in text  # LeRobot embeds meta/info.json
    assert hub.PAPER_TITLE in text


def test_push_uploads_the_dataset_and_card(tomm_dataset, monkeypatch):
    """LeRobot's own push_to_hub, stopped at huggingface_hub's HfApi / upload_file calls."""
    from huggingface_hub import HfApi, repocard
    from huggingface_hub.utils import filter_repo_objects

    monkeypatch.setenv("HF_HUB_OFFLINE", "1")  # anything unpatched that tries the network fails
    calls: dict[str, list] = {}

    def record(name):
        def fn(*args, **kwargs):
            calls.setdefault(name, []).append(kwargs)
            return None
        return fn

    card_text = {}

    def fake_upload_file(**kwargs):
        card_text["README.md"] = Path(kwargs["path_or_fileobj"]).read_text()
        calls.setdefault("upload_file", []).append(kwargs)

    with mock.patch.object(HfApi, "create_repo", record("create_repo")), \
            mock.patch.object(HfApi, "upload_folder", record("upload_folder")), \
            mock.patch.object(HfApi, "delete_tag", record("delete_tag")), \
            mock.patch.object(HfApi, "create_tag", record("create_tag")), \
            mock.patch.object(repocard, "upload_file", fake_upload_file), \
            mock.patch.object(repocard.RepoCard, "validate", lambda self, repo_type=None: None):
        ds = LeRobotDataset(REPO, root=tomm_dataset)
        hub.push_dataset(ds, "tomm", private=True, extra="Recorded with 8 demonstrations per condition.")

    assert calls["create_repo"] == [{"repo_id": REPO, "private": True, "repo_type": "dataset", "exist_ok": True}]
    (upload,) = calls["upload_folder"]
    assert upload["repo_id"] == REPO and upload["repo_type"] == "dataset"
    assert Path(upload["folder_path"]) == tomm_dataset
    local = [str(p.relative_to(tomm_dataset)) for p in tomm_dataset.rglob("*") if p.is_file()]
    uploaded = set(filter_repo_objects(local, allow_patterns=upload["allow_patterns"],
                                       ignore_patterns=upload["ignore_patterns"]))
    assert {"meta/info.json", "meta/stats.json", "meta/tasks.parquet", f"meta/{collect.PROTOCOL_FILE}"} <= uploaded
    assert any(p.startswith("data/") for p in uploaded)
    if collect.DEFAULT_STORAGE == "video":
        assert any(p.startswith("videos/observation.images.left/") for p in uploaded)
    assert not any(p.startswith("images/") for p in uploaded)
    assert calls["create_tag"][0]["tag"] == "v3.0"
    (card_call,) = calls["upload_file"]
    assert card_call["path_in_repo"] == "README.md" and card_call["repo_type"] == "dataset"
    assert "tomm_sim" in _front_matter(card_text["README.md"])["tags"]
    assert "24 episodes" in card_text["README.md"]
    assert "Recorded with 8 demonstrations per condition." in card_text["README.md"]  # collect's departure note


def test_push_rejects_a_malformed_repo_id(tomm_dataset):
    ds = LeRobotDataset(REPO, root=tomm_dataset)
    ds.repo_id = "not a repo"
    with pytest.raises(ValueError, match="owner/name"):
        hub.push_dataset(ds, "tomm")


@pytest.mark.parametrize("bad", ["x", "a/b/c", "me/a--b", "me/.hidden", ""])
def test_validate_repo_id(bad):
    with pytest.raises(ValueError):
        hub.validate_repo_id(bad)
    assert hub.validate_repo_id("me/tomm_box_lift") == "me/tomm_box_lift"


PULL = """
import sys
from lerobot.datasets import LeRobotDataset
from huggingface_hub.errors import OfflineModeIsEnabled
ds = LeRobotDataset(sys.argv[1], revision="main")
print("EPISODES", ds.num_episodes, "FRAMES", ds.num_frames, "ROOT", ds.root)
item = ds[200]
print("SHAPE", tuple(item["observation.images.left"].shape), "WIDTH", float(item["condition.width_m"]))
try:
    LeRobotDataset(sys.argv[1])
    print("DEFAULT ok")
except OfflineModeIsEnabled:
    print("DEFAULT needs-network")
"""


def test_offline_pull_from_a_prepared_hub_cache(tomm_dataset, tmp_path):
    home = tmp_path / "lerobot_home"
    snapshot = hub.seed_hub_cache(tomm_dataset, REPO, home / "hub")
    repo_folder = home / "hub" / "datasets--me--tomm_box_lift"
    assert (repo_folder / "refs" / "main").read_text() == snapshot.name
    assert (snapshot / "meta" / "info.json").is_symlink()
    env = {**os.environ, "HF_LEROBOT_HOME": str(home), "HF_HUB_OFFLINE": "1"}
    proc = subprocess.run([sys.executable, "-c", PULL, REPO], env=env, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout
    assert "EPISODES 2 FRAMES 360" in out and f"ROOT {snapshot}" in out
    assert "SHAPE (3, 64, 64)" in out
    width = float(out.split("WIDTH ")[1].split()[0])
    assert np.isclose(width, 0.26)
    # LeRobot resolves its default revision ('v3.0') by listing the repo's tags on the Hub;
    # offline, pass revision="main" (lerobot-train: --dataset.revision=main).
    assert "DEFAULT needs-network" in out


POLICY_PULL = """
import sys
import lerobot_hdpl
from lerobot.configs.policies import PreTrainedConfig
from lerobot.policies.factory import get_policy_class
cfg = PreTrainedConfig.from_pretrained(sys.argv[1])
policy = get_policy_class(cfg.type).from_pretrained(sys.argv[1])
print("POLICY", cfg.type, sum(p.numel() for p in policy.parameters()))
"""


def test_offline_policy_checkpoint_from_a_prepared_hub_cache(tomm_dataset, tmp_path):
    pytest.importorskip("lerobot_hdpl.policies.hierarchical_sarnn")
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.datasets import LeRobotDatasetMetadata
    from lerobot.policies.factory import make_policy

    meta = LeRobotDatasetMetadata(REPO, root=tomm_dataset)
    cfg = PreTrainedConfig.get_choice_class("hierarchical_sarnn")(device="cpu")
    policy = make_policy(cfg, ds_meta=meta)
    ckpt = tmp_path / "ckpt"
    policy.save_pretrained(ckpt)
    hub.seed_hub_cache(ckpt, "me/hdpl_policy", tmp_path / "hf_cache", revisions=("main",), repo_type="model")
    env = {**os.environ, "HF_HUB_CACHE": str(tmp_path / "hf_cache"), "HF_HUB_OFFLINE": "1"}
    proc = subprocess.run([sys.executable, "-c", POLICY_PULL, "me/hdpl_policy"], env=env, capture_output=True,
                          text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-3000:]
    n_params = sum(p.numel() for p in policy.parameters())
    assert f"POLICY hierarchical_sarnn {n_params}" in proc.stdout


def test_collect_push_flag_pushes_the_finished_dataset(tmp_path, monkeypatch):
    pushed = []
    monkeypatch.setattr(hub, "push_dataset", lambda ds, family, private=None, extra="": pushed.append(
        (ds.repo_id, family, ds.num_episodes, private, extra)))
    parser = argparse.ArgumentParser()
    collect.add_arguments(parser)
    args = parser.parse_args(["--robot", "tomm", "--root", str(tmp_path / "p"), "--repo-id", "me/pushed",
                              "--episodes", "1", "--storage", "png", "--push", "--private", "--no-progress"])
    assert collect.run(args) == 0
    assert pushed == [("me/pushed", "tomm", 1, True, "")]  # the paper's protocol: no departure noted

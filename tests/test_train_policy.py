"""End to end through the installed LeRobot commands: lerobot-train (plain, --resume, accelerate with
2 CPU processes) on a small synthetic TOMM-shaped dataset, checkpoint -> select_action, lerobot-eval."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

import lerobot_hdpl  # noqa: F401  (registers the policy and env types in this process)
from lerobot_hdpl.experiments.pipeline import DONE_MARKER, interrupted_at_step

pytestmark = pytest.mark.slow

BIN = Path(sys.executable).parent
EPISODE_LEN = 8
STATE_NAMES = [
    f"{s}_{n}" for s in ("left", "right") for n in ("hand_x", "hand_y", "hand_z", "force", "proximity")
]
ACTION_NAMES = [f"{s}_hand_{a}" for s in ("left", "right") for a in "xyz"]


def _env() -> dict:
    # One thread per process: the test machines are shared and OpenMP spin-waits badly when oversubscribed.
    return dict(
        os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", HF_HUB_OFFLINE="1", WANDB_MODE="disabled"
    )


@pytest.fixture(scope="module")
def dataset_root(tmp_path_factory) -> Path:
    from lerobot.datasets import LeRobotDataset

    root = tmp_path_factory.mktemp("ds") / "tomm_synthetic"
    image = {"dtype": "image", "shape": (64, 64, 3), "names": ["height", "width", "channels"]}
    features = {
        "observation.images.left": image,
        "observation.images.right": image,
        "observation.state": {"dtype": "float32", "shape": (10,), "names": STATE_NAMES},
        "action": {"dtype": "float32", "shape": (6,), "names": ACTION_NAMES},
    }
    ds = LeRobotDataset.create(
        "hdpl/tomm_synthetic", fps=10, features=features, root=root, robot_type="tomm_sim", use_videos=False
    )
    rng = np.random.default_rng(0)
    for _ in range(3):
        for t in range(EPISODE_LEN):
            ds.add_frame(
                {
                    "observation.images.left": rng.integers(0, 255, (64, 64, 3), dtype=np.uint8),
                    "observation.images.right": rng.integers(0, 255, (64, 64, 3), dtype=np.uint8),
                    "observation.state": (rng.random(10) + t).astype(np.float32),
                    "action": (rng.random(6) + t).astype(np.float32),
                    "task": "lift the box with both hands",
                }
            )
        ds.save_episode()
    ds.finalize()
    return root


def _train(kind: str, root: Path, out: Path, steps: int, *extra: str, launcher: list[str] | None = None):
    cmd = [
        *(launcher or []),
        str(BIN / "lerobot-train"),
        f"--policy.type={kind}",
        "--dataset.repo_id=hdpl/tomm_synthetic",
        f"--dataset.root={root}",
        f"--policy.sequence_length={EPISODE_LEN}",
        "--policy.device=cpu",
        "--policy.push_to_hub=false",
        "--batch_size=2",
        f"--steps={steps}",
        f"--save_freq={steps}",
        "--log_freq=1",
        "--num_workers=0",
        f"--output_dir={out}",
        "--wandb.enable=false",
        *extra,
    ]
    return _run(cmd)


def _run(cmd: list[str]) -> str:
    proc = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=300)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"{' '.join(cmd)}\n{log[-4000:]}"
    return log


def _load_and_act(checkpoint: Path, root: Path) -> torch.Tensor:
    from lerobot.datasets import LeRobotDataset
    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    config = json.loads((checkpoint / "config.json").read_text())
    policy = get_policy_class(config["type"]).from_pretrained(checkpoint)
    pre, post = make_pre_post_processors(policy.config, pretrained_path=str(checkpoint))
    ds = LeRobotDataset("hdpl/tomm_synthetic", root=root)
    policy.reset()
    actions = []
    for i in range(EPISODE_LEN):
        frame = ds[i]
        obs = {
            k: frame[k] for k in ("observation.images.left", "observation.images.right", "observation.state")
        }
        actions.append(post(policy.select_action(pre(obs))))
    actions = torch.cat(actions)
    assert actions.shape == (EPISODE_LEN, 6) and torch.isfinite(actions).all()
    return actions


def _has_tomm_env() -> bool:
    try:
        from lerobot.envs.configs import EnvConfig

        import lerobot_hdpl.envs  # noqa: F401

        return "tomm" in EnvConfig.get_known_choices()
    except Exception:
        return False


@pytest.mark.parametrize("kind", ["hierarchical_sarnn", "single_sarnn"])
def test_lerobot_train_checkpoint_select_action_and_eval(kind, dataset_root, tmp_path):
    log = _train(kind, dataset_root, tmp_path / "train", 2)
    assert "step:2" in log and "image_loss" in log
    checkpoint = tmp_path / "train" / "checkpoints" / "last" / "pretrained_model"
    _load_and_act(checkpoint, dataset_root)
    if not _has_tomm_env():
        pytest.skip("no `tomm` env type registered: lerobot-eval leg skipped")
    _run(
        [
            str(BIN / "lerobot-eval"),
            f"--policy.path={checkpoint}",
            "--policy.device=cpu",
            "--env.type=tomm",
            "--env.episode_length=4",
            "--eval.n_episodes=1",
            "--eval.batch_size=1",
            f"--output_dir={tmp_path / 'eval'}",
        ]
    )
    info = json.loads((tmp_path / "eval" / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 1


def test_lerobot_train_resume_continues_the_run(dataset_root, tmp_path):
    out = tmp_path / "train"
    # Start from the shipped CPU-budget config, pointed at the synthetic dataset.
    shipped = Path(__file__).parents[1] / "configs" / "hierarchical_sarnn_tomm_cpu.json"
    _run(
        [
            str(BIN / "lerobot-train"),
            f"--config_path={shipped}",
            "--dataset.repo_id=hdpl/tomm_synthetic",
            f"--dataset.root={dataset_root}",
            f"--policy.sequence_length={EPISODE_LEN}",
            "--batch_size=2",
            "--steps=2",
            "--save_freq=2",
            "--log_freq=1",
            "--num_workers=0",
            f"--output_dir={out}",
        ]
    )
    # A run without reproduce's done marker is one that a rerun resumes, from its last save.
    assert interrupted_at_step(out) == 2
    config_path = out / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    log = _run(
        [
            str(BIN / "lerobot-train"),
            f"--config_path={config_path}",
            "--resume=true",
            "--steps=4",
            "--save_freq=2",
        ]
    )
    assert "step:3" in log and "step:1 " not in log
    from safetensors.torch import load_file

    weights = load_file(out / "checkpoints" / "000004" / "pretrained_model" / "model.safetensors")
    assert int(weights["train_steps"]) == 4  # the point-loss ramp continued across the resume
    assert interrupted_at_step(out) == 4
    (out / DONE_MARKER).write_text("{}")
    assert interrupted_at_step(out) is None


def test_accelerate_launch_two_cpu_processes(dataset_root, tmp_path):
    launcher = [
        str(BIN / "accelerate"),
        "launch",
        "--multi_gpu",  # on a machine without GPUs with policy.device=cpu this is DDP over gloo on the CPU
        "--num_processes=2",
        "--num_machines=1",
        "--num_cpu_threads_per_process=1",
        "--mixed_precision=no",
        "--dynamo_backend=no",
        f"--main_process_port={29500 + os.getpid() % 1000}",
    ]
    log = _train(
        "hierarchical_sarnn", dataset_root, tmp_path / "train", 2, "--batch_size=1", launcher=launcher
    )
    assert "Effective batch size: 1 x 2 = 2" in log
    assert (tmp_path / "train" / "checkpoints" / "000002" / "pretrained_model" / "model.safetensors").exists()

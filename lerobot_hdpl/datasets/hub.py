"""The Hub side of the demonstration datasets: repo ids, the dataset card, push, offline pull.

Pushing goes through LeRobot's own `LeRobotDataset.push_to_hub`, which uploads the dataset
folder and a dataset card made from LeRobot's card template; this module only supplies what
the card says (the paper's protocol, tags, the robot type) through the template's fields.
Pulling is stock `LeRobotDataset(repo_id)`; `seed_hub_cache` writes a dataset into a Hub
cache folder the way `huggingface_hub.snapshot_download` stores it, so machines without
network (and the tests) can load it with `HF_HUB_OFFLINE=1`.
"""

from __future__ import annotations

import hashlib
import os
import shutil
from pathlib import Path

PAPER_TITLE = (
    "Real-time Coordinated Motion Generation: A Hierarchical Deep Predictive Learning Model for Bimanual Tasks"
)

PROTOCOLS = {
    "tomm": {
        "robot": "TOMM (two UR5 arms, Allegro hands, skin force and proximity), simulated",
        "teaching": "HTC Vive teleoperation on the real robot; here the scripted demonstrator",
        "objects": "cardboard boxes 26 cm and 32 cm wide",
        "protocol": "2 sizes x 3 positions x 4 demonstrations = 24 episodes",
        "sampling": "10 Hz, 18 s, 180 frames per episode",
        "state": "left_/right_ hand_x, hand_y, hand_z (m), force (N), proximity (m): 10 values",
        "action": "next 10 Hz hand position targets, 3 per side: 6 values",
    },
    "airec": {
        "robot": "AIREC (two 7-DoF arms, 6-DoF hands, fingertip force sensors), simulated",
        "teaching": "remote lead-through device on the real robot; here the scripted demonstrator",
        "objects": "fabric box 33.2 cm, cardboard 36.2 cm, blue plastic 34.8 cm, white plastic 34.8 cm",
        "protocol": "4 objects x 3 positions x 4 demonstrations = 48 episodes",
        "sampling": "10 Hz, 15.1 s, 151 frames per episode",
        "state": "left_/right_ joint_1..6 (rad), index_force_1..4, middle_force_1..4 (N): 28 values",
        "action": "next 10 Hz joint targets, 6 per side: 12 values",
    },
}


def validate_repo_id(repo_id: str) -> str:
    """'owner/name' as the Hub accepts it, or a ValueError saying what is wrong."""
    from huggingface_hub.utils import HFValidationError
    from huggingface_hub.utils import validate_repo_id as hf_validate

    if not isinstance(repo_id, str) or repo_id.count("/") != 1 or not all(repo_id.split("/")):
        raise ValueError(f"repo id must look like 'owner/name' (e.g. 'me/tomm_box_lift'), got {repo_id!r}")
    try:
        hf_validate(repo_id)
    except HFValidationError as exc:
        raise ValueError(f"invalid repo id {repo_id!r}: {exc}") from exc
    return repo_id


def card_tags(family: str, robot_type: str) -> list[str]:
    """Tags for the card (LeRobot adds 'LeRobot' itself)."""
    return ["lerobot-hdpl", "bimanual", "box-lifting", "sarnn", family, robot_type, "simulation"]


def card_kwargs(family: str, robot_type: str, extra: str = "") -> dict:
    """Fields of LeRobot's dataset card template: description with the protocol, paper, license."""
    p = PROTOCOLS[family]
    lines = [
        f"Demonstrations of bimanual box lifting for the hierarchical deep predictive learning "
        f"model (Left/Right/Union-LSTM SARNN), recorded with `lerobot-hdpl collect`.",
        "",
        f"- **Robot type:** `{robot_type}` ({p['robot']})",
        f"- **Teaching:** {p['teaching']}",
        f"- **Taught objects:** {p['objects']}",
        f"- **Protocol:** {p['protocol']}",
        f"- **Sampling:** {p['sampling']}",
        "- **Images:** `observation.images.left` / `observation.images.right`, 64x64x3, the head "
        "camera cropped to each side",
        f"- **observation.state:** {p['state']}",
        f"- **action:** {p['action']}",
        "- **Condition of each episode:** per-frame features `condition.object_index`, "
        "`condition.width_m`, `condition.position_index`, `condition.repetition` (constant "
        "within an episode; object names in the feature's `names`), and the task string",
    ]
    if extra:
        lines += ["", extra]
    return {
        "dataset_description": "\n".join(lines),
        "paper": PAPER_TITLE,
        "url": "https://github.com/huggingface/lerobot (plugin: lerobot_policy_hdpl)",
        "license": "apache-2.0",
    }


def write_card(dataset, family: str, extra: str = "") -> Path:
    """Write the dataset card as README.md in the dataset folder (what push_to_hub would publish)."""
    from lerobot.datasets.utils import create_lerobot_dataset_card

    robot_type = dataset.meta.robot_type
    card = create_lerobot_dataset_card(
        tags=card_tags(family, robot_type), dataset_info=dataset.meta.info, repo_id=dataset.repo_id,
        **card_kwargs(family, robot_type, extra),
    )
    path = Path(dataset.root) / "README.md"
    card.save(path)
    return path


def push_dataset(dataset, family: str, private: bool | None = None, extra: str = "", **kwargs) -> None:
    """`LeRobotDataset.push_to_hub` with this project's card and tags (`extra`: as for `write_card`)."""
    validate_repo_id(dataset.repo_id)
    robot_type = dataset.meta.robot_type
    dataset.push_to_hub(
        tags=card_tags(family, robot_type), private=private, **card_kwargs(family, robot_type, extra), **kwargs
    )


def seed_hub_cache(
    dataset_root: str | Path,
    repo_id: str,
    cache_dir: str | Path,
    revisions: tuple[str, ...] = ("main", "v3.0"),
    commit: str | None = None,
    repo_type: str = "dataset",
) -> Path:
    """Store a local dataset folder in a Hub cache as `snapshot_download` would have.

    Layout (huggingface_hub's cache): `<cache>/datasets--<owner>--<name>/blobs/<sha256>`,
    `snapshots/<commit>/<path>` symlinking to the blob, `refs/<revision>` holding the commit.
    With LeRobot datasets, `cache_dir` is `$HF_LEROBOT_HOME/hub`; a policy checkpoint folder
    (`repo_type="model"`) goes to huggingface_hub's own cache (`$HF_HUB_CACHE`), where
    `--policy.path=<owner>/<name>` finds it offline. Returns the snapshot folder.
    """
    validate_repo_id(repo_id)
    src = Path(dataset_root)
    files = sorted(p for p in src.rglob("*") if p.is_file() and "images" not in p.relative_to(src).parts[:1]
                   and ".cache" not in p.relative_to(src).parts)
    if commit is None:
        digest = hashlib.sha1()
        for p in files:
            digest.update(str(p.relative_to(src)).encode())
            digest.update(hashlib.sha1(p.read_bytes()).digest())
        commit = digest.hexdigest()
    if repo_type not in ("dataset", "model"):
        raise ValueError(f"repo_type must be 'dataset' or 'model', got {repo_type!r}")
    repo_folder = Path(cache_dir) / (f"{repo_type}s--" + repo_id.replace("/", "--"))
    snapshot = repo_folder / "snapshots" / commit
    (repo_folder / "blobs").mkdir(parents=True, exist_ok=True)
    for p in files:
        data = p.read_bytes()
        blob = repo_folder / "blobs" / hashlib.sha256(data).hexdigest()
        if not blob.exists():
            shutil.copyfile(p, blob)
        link = snapshot / p.relative_to(src)
        link.parent.mkdir(parents=True, exist_ok=True)
        if link.exists() or link.is_symlink():
            link.unlink()
        os.symlink(os.path.relpath(blob, link.parent), link)
    (repo_folder / "refs").mkdir(exist_ok=True)
    for revision in revisions:
        (repo_folder / "refs" / revision).write_text(commit)
    return snapshot

"""Checks with clear messages: does a dataset fit a robot, may a folder receive a new dataset."""

from __future__ import annotations

import json
from pathlib import Path

from lerobot.utils.constants import ACTION, OBS_STR


class DatasetMismatch(ValueError):
    """A dataset's features, fps or robot type do not match what is being recorded."""


def robot_dataset_features(robot, use_videos: bool) -> dict:
    """The LeRobot dataset features lerobot-record would derive from `robot` (stock helpers)."""
    from lerobot.utils.feature_utils import hw_to_dataset_features

    return {
        **hw_to_dataset_features(robot.action_features, ACTION, use_videos),
        **hw_to_dataset_features(robot.observation_features, OBS_STR, use_videos),
    }


def check_features_match(dataset_features: dict, expected: dict, where: str) -> None:
    """Raise DatasetMismatch naming each feature whose dtype, shape or names differ."""
    problems = []
    for key, ft in expected.items():
        have = dataset_features.get(key)
        if have is None:
            problems.append(f"  {key}: missing from the dataset")
            continue
        for field in ("dtype", "shape", "names"):
            a, b = have.get(field), ft.get(field)
            if field == "shape":
                a, b = tuple(a or ()), tuple(b or ())
            if field == "names" and ft.get("dtype") in ("image", "video"):
                continue
            if a != b:
                problems.append(f"  {key}.{field}: dataset has {a}, the robot gives {b}")
    for key in dataset_features:
        if key.startswith((OBS_STR, ACTION)) and key not in expected:
            problems.append(f"  {key}: in the dataset but not produced by the robot")
    if problems:
        raise DatasetMismatch(f"the dataset at {where} does not match the robot's features:\n" + "\n".join(problems))


def check_dataset_for_robot(meta, robot, fps: int | None = None) -> None:
    """A dataset (its LeRobotDatasetMetadata) fits `robot`: robot type, fps, features."""
    use_videos = len(meta.video_keys) > 0
    if meta.robot_type != robot.name:
        raise DatasetMismatch(f"the dataset at {meta.root} was recorded with robot {meta.robot_type!r}, not {robot.name!r}")
    if fps is not None and meta.fps != fps:
        raise DatasetMismatch(f"the dataset at {meta.root} is {meta.fps} fps, not {fps}")
    check_features_match(meta.features, robot_dataset_features(robot, use_videos), str(meta.root))


def recorded_episodes(root: Path) -> int | None:
    """How many episodes the LeRobotDataset in `root` holds (its meta/info.json); None: none there."""
    info = Path(root) / "meta" / "info.json"
    return int(json.loads(info.read_text())["total_episodes"]) if info.is_file() else None


def describe_existing(root: Path) -> str | None:
    """None when `root` may receive a new dataset (missing or empty); else what is there."""
    root = Path(root)
    if not root.exists():
        return None
    if not root.is_dir():
        return f"{root} exists and is not a folder"
    if not any(root.iterdir()):
        return None
    info = root / "meta" / "info.json"
    if info.is_file():
        try:
            data = json.loads(info.read_text())
            return (f"{root} already holds a LeRobot dataset (robot_type {data.get('robot_type')!r}, "
                    f"{data.get('total_episodes')} episodes)")
        except (OSError, ValueError):
            return f"{root} holds a dataset whose meta/info.json cannot be read"
    return f"{root} exists and is not empty (and is not a LeRobot dataset)"

"""The demonstrations a checkpoint learned from, as `lerobot-hdpl collect` recorded them.

lerobot-train saves a train_config.json beside the weights that names the dataset; `collect`
records its settings beside the dataset (`datasets.collect.recorded_setting`). `handover` and
`figures` run their demonstrator as those demonstrations were recorded (a firm or an eased grip,
how deep it eases and squeezes, whether it closes by touch and how it hesitates), so that the episodes they set
beside the policy's are the kind it learned from.
"""

from __future__ import annotations

import json
from pathlib import Path

from lerobot_hdpl.datasets.collect import recorded_setting, recorded_settings


def training_dataset(checkpoint: Path) -> Path | None:
    """The folder of the dataset the policy in `checkpoint` was trained on that holds `collect`'s
    record: the one named in the train_config.json lerobot-train saves beside the weights (no root:
    LeRobot's local copy of the repo id). None where that cannot be told: no train_config.json (a
    policy saved by hand), the dataset not there, or one `collect` did not record."""
    config = Path(checkpoint) / "train_config.json"
    if not config.is_file():
        return None
    train_config = json.loads(config.read_text())
    dataset = train_config.get("dataset") or {}
    if dataset.get("root"):
        roots = _dataset_root_candidates(Path(dataset["root"]), Path(checkpoint), train_config.get("output_dir"))
    elif isinstance(dataset.get("repo_id"), str):
        from lerobot.utils.constants import HF_LEROBOT_HOME

        roots = [Path(HF_LEROBOT_HOME) / dataset["repo_id"]]
    else:
        return None
    return next((root for root in roots if recorded_settings(root) is not None), None)


def trained_on_eased_grip(checkpoint: Path) -> tuple[bool, Path] | None:
    """Whether the policy in `checkpoint` learned from `collect --ease-grip` demonstrations, and the
    dataset folder that tells (`training_dataset`); None where that cannot be told."""
    root = training_dataset(checkpoint)
    return None if root is None else (bool(recorded_setting(root, "ease_grip")), root)


def demonstrator_settings(checkpoint: Path) -> dict[str, object]:
    """The box-lift env arguments that make its demonstrator record as the policy's training
    demonstrations were (`ease_grip`, `eased_grip_depth_m`, `guarded_close`, `close_hesitation_steps`,
    `squeeze_by_force`, `squeeze_depth_m`, `stay_after_release`);
    {} where unknown: the plain demonstrator."""
    root = training_dataset(checkpoint)
    if root is None:
        return {}
    record = recorded_settings(root)
    settings = {"ease_grip": bool(record["ease_grip"]), "guarded_close": bool(record["guarded_close"])}
    if settings["ease_grip"]:
        settings["eased_grip_depth_m"] = record["eased_grip_depth_m"]
    hesitation = float(record["close_hesitation_steps"] or 0.0)
    if settings["guarded_close"] and hesitation:
        settings["close_hesitation_steps"] = hesitation
    if settings["guarded_close"] and record["squeeze_by_force"]:
        settings["squeeze_by_force"] = True
    if record.get("squeeze_depth_m") is not None:
        settings["squeeze_depth_m"] = tuple(record["squeeze_depth_m"])
    if record["stay_after_release"]:
        settings["stay_after_release"] = True
    return settings


def _dataset_root_candidates(root: Path, checkpoint: Path, output_dir: str | None) -> list[Path]:
    """Where a train_config.json's dataset root may be. lerobot-train saves a relative root as given,
    relative to the folder it ran in: that is this working directory if it is the same one, else the
    folder the checkpoint path and a relative `output_dir` give (`<there>/<output_dir>/checkpoints/
    <step>/pretrained_model`), so that a handover or figures run from elsewhere still finds the dataset."""
    if root.is_absolute():
        return [root]
    candidates = [root]
    if output_dir and not Path(output_dir).is_absolute():
        tail = (*Path(output_dir).parts, "checkpoints")
        parts = checkpoint.absolute().parts[:-2]  # drop <step>/pretrained_model
        if len(parts) > len(tail) and parts[-len(tail):] == tail:
            candidates.append(Path(*parts[: -len(tail)]) / root)
    return candidates

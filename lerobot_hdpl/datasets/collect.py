"""`lerobot-hdpl collect`: record the paper's demonstration protocol as a LeRobotDataset v3.0.

    lerobot-hdpl collect --robot tomm|airec --root DIR [--repo-id ID] [--seed N]

TOMM: 2 box sizes x 3 positions x 4 demonstrations = 24 episodes of 180 frames; AIREC:
4 objects x 3 positions x 4 demonstrations = 48 episodes of 151 frames; 10 fps. The frames go
through the same path as `lerobot-record`: the sim robot (`tomm_sim` / `airec_sim`) gives the
observation, the `bimanual_scripted` teleoperator gives the action, LeRobot's
`build_dataset_frame` / `add_frame` / `save_episode` store them; only the pacing differs
(as fast as the sim runs, not in real time) and each episode is reset to its protocol
condition explicitly.

Episode i has condition index i // 4 (the env's `taught` order: sizes/objects within
positions), repetition i % 4 and reset seed `seed + i` (a demonstration that does not end in
`success` is retried with seed `seed + i + 1000 * k`, k = 1, 2, ...; the seed used is stored).
Each episode carries its condition twice: as per-frame features `condition.object_index`,
`condition.width_m`, `condition.position_index`, `condition.repetition` (stock
`LeRobotDataset` returns them with every frame; policies ignore non-`observation.`/`action`
keys), and in `meta/hdpl_protocol.json` with the object names, seeds and outcomes. The task
string names the object and position.

`--command-noise STD` records DART demonstrations (Laskey et al. 2017): the robot is sent each
command plus a slowly wandering offset (`envs.expert.CommandNoise`), and the frame stores the
clean command, so the data shows states off the plain demonstrations with the command that leads
back. A demonstration the noise makes fail is retried like any other.

`--guarded-close` records a demonstrator that reaches a pre-grasp pose fixed on the table,
whatever box stands where, and closes each hand at a steady speed until it touches the face
(`BoxLiftEnv.guarded_close`; TOMM's palm, AIREC's fingertip pads): the close ends at the touch
the hand senses, not at a time, and the first hand there waits, touching, for the other.

`--close-hesitation-steps H` (with `--guarded-close`) has each hand wait up to H control steps
before its close and stop up to H steps part-way through it, each pause drawn on its own, as a
teleoperator hesitates: the hands close late, out of step, and the first one waits at its face.

`--squeeze-by-force` (with `--guarded-close`) has each hand press, from the touch until the set-down
box has settled, by how far its palm's force is from the plan's (`BoxLiftEnv.squeeze_by_force`):
the squeeze ends at a felt force, and each recorded command is a function of the force it sensed.
`--squeeze-overpress-mm MM` (with `--squeeze-by-force`) pushes both hands up to MM past their squeeze
a few times per episode, for 1-3 steps each, in the command sent only: the recorded commands are the
regulator's, so the data show the back-off from a force well over the wanted one (DART for the squeeze).

`--placement-jitter-mm MM` places each demonstration's box up to MM from its table mark on each
horizontal axis (default 5, the env's): the same 24 or 48 episodes and marks, but the hands' taught
states spread wider around each position, as a person placing the box less carefully would make them.

`--squeeze-depth-mm LOW HIGH` has the demonstrator squeeze each demonstration's box LOW..HIGH mm past
its faces, drawn per episode, instead of its own range (TOMM 14-24 mm): the lift then follows lighter
squeezes as well as firm ones, so a policy need not wait for a firm one before it lifts.

`--demos-per-condition N` records N demonstrations of each condition instead of the paper's 4
(TOMM 6 x N episodes, AIREC 12 x N): episode i then has condition i // N and repetition i % N.

An interrupted run keeps every finished episode: on Ctrl-C, SIGTERM or an error the episode
in progress is dropped and the dataset finalized, so stock `LeRobotDataset` reads it at once,
and running the same command again resumes after the last finished episode. Against a hard
kill (SIGKILL, power loss) the dataset is checkpointed every `--checkpoint-every` episodes
(default 4: finalized, its meta/ copied aside, reopened with `LeRobotDataset.resume`); the
next run returns such a folder to its last checkpoint and goes on from there. A folder that holds another dataset, or a dataset recorded with other arguments, is
refused with a message saying what is there.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import os
import shutil
import signal
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

logger = logging.getLogger(__name__)

FPS = 10
RETRY_SEED_STRIDE = 1000
CONDITION_KEYS = ("condition.object_index", "condition.width_m", "condition.position_index", "condition.repetition")
PROTOCOL_FILE = "hdpl_protocol.json"
RECORD_DEFAULTS = {"command_noise": 0.0, "ease_grip": False, "eased_grip_depth_m": 0.003, "guarded_close": False,
                   "placement_jitter_m": 0.005, "close_hesitation_steps": 0.0, "squeeze_by_force": False,
                   "squeeze_overpress_m": 0.0, "demos_per_condition": 4, "squeeze_depth_m": None,
                   "stay_after_release": False}
"""Values of sidecar fields added after the first recordings, for folders written before them."""


@dataclass(frozen=True)
class Protocol:
    family: str
    robot_type: str
    n_conditions: int
    demos_per_condition: int
    frames: int

    @property
    def n_episodes(self) -> int:
        return self.n_conditions * self.demos_per_condition


MAX_DEMOS_PER_CONDITION = 40
"""`--demos-per-condition` at most: 10x the paper's, 240 TOMM / 480 AIREC episodes."""


PROTOCOLS = {
    # paper section V-A: 2 sizes x 3 positions, 4 demonstrations each, 18 s at 10 Hz
    "tomm": Protocol("tomm", "tomm_sim", n_conditions=6, demos_per_condition=4, frames=180),
    # paper section V-B: 4 objects x 3 positions, 4 demonstrations each, 15.1 s at 10 Hz
    "airec": Protocol("airec", "airec_sim", n_conditions=12, demos_per_condition=4, frames=151),
}

# Image storage, measured on the 2-core development machine (LeRobot 0.6.1, PyAV decoding;
# torchcodec does not load there), two 64x64 cameras:
#   read one whole-episode window (all frames, both cameras, state, action; what the SARNN
#   policies train on: full BPTT from the first frame):
#       AIREC protocol, 48 x 151:   PNG-in-parquet 293 ms (515 frames/s)   video 119 ms (1267 frames/s)
#       AIREC sim, 4 x 151 frames:  PNG-in-parquet 511 ms (296 frames/s)   video 156 ms (970 frames/s)
#       synthetic, 24 x 180 frames: PNG-in-parquet 464 ms (388 frames/s)   video 139 ms (1292 frames/s)
#   read single random frames: PNG 1022 / 1032 / 848 frames/s, video 170 / 140 / 194 frames/s
#   write: synthetic 24 x 180 PNG 16.5 s, video 27.8 s; AIREC protocol 121 s vs 130 s wall on a
#   loaded machine; size 23.3 MB vs 10.3 MB (AIREC protocol)
# (`python benchmarks/bench_collect.py storage`, `... read DIR_PNG DIR_VIDEO`). Training reads
# whole episodes, where video is 2.5-3.3x faster, so video is the default; `--storage png`
# suits policies that sample single frames (4-7x faster there).
DEFAULT_STORAGE = "video"
STREAMING_ENCODING = False


def default_repo_id(robot: str) -> str:
    return f"hdpl/{robot}_box_lift"


def recorded_settings(root: Path) -> dict | None:
    """The arguments `collect` recorded the dataset in `root` with (`command_noise`, `ease_grip`,
    `seed`, ...), a field older folders lack as its `RECORD_DEFAULTS` value. None where `root` holds
    no collect record: a dataset from `lerobot-record`, or none at all."""
    sidecar = Path(root) / "meta" / PROTOCOL_FILE
    if not sidecar.is_file():
        return None
    return {**RECORD_DEFAULTS, **json.loads(sidecar.read_text())}


def recorded_setting(root: Path, key: str) -> object | None:
    """One of `recorded_settings(root)`; None where there is no collect record (or no such field)."""
    record = recorded_settings(root)
    return None if record is None else record.get(key)


def metres(value_mm: float | None) -> float | None:
    """A `--...-mm` flag's value in metres (`--eased-grip-depth-mm`, `--placement-jitter-mm`,
    `--squeeze-overpress-mm`); None where it was not given."""
    return None if value_mm is None else value_mm / 1000


def squeeze_depth_m(values_mm) -> list[float] | None:
    """`--squeeze-depth-mm LOW HIGH` (collect, reproduce, handover) as [low, high] metres (a list: as
    the sidecar's JSON stores it), None where it was not given; a ValueError naming the flag for a
    range the env refuses (`envs.box_lift.checked_squeeze_depth`)."""
    if values_mm is None:
        return None
    from lerobot_hdpl.envs.box_lift import checked_squeeze_depth

    try:
        return list(checked_squeeze_depth([metres(v) for v in values_mm]))
    except ValueError as exc:
        raise ValueError(f"--squeeze-depth-mm (LOW HIGH in mm): {exc}") from None


# The ways a recording may differ from the paper's plain demonstrations, as one table: collect's
# flags, and the ones `reproduce` passes on to it (`add_demonstration_arguments`, `demonstration_flags`).
# Each help says what collect records; the order is the order reproduce passes them on in.
DEMONSTRATION_FLAGS: dict[str, dict] = {
    "--command-noise": dict(
        type=float, default=0.0,
        help="DART: send the demonstrator's commands with this much slowly wandering noise "
             "(expert.CommandNoise; rad for AIREC, m for TOMM) while recording its clean commands "
             "(default 0: the paper's plain demonstrations). Measured: AIREC's demonstrator still succeeds 12/12 "
             "at 0.02 rad, 7/12 at 0.04; TOMM's is ~10x less tolerant, 8/12 at 0.01 m (failures are "
             "retried with other seeds, and after --max-retries kept with a warning)"),
    "--ease-grip": dict(
        action="store_true",
        help="the demonstrator relaxes its squeeze on the set-down box before letting go, so that a "
             "firm still squeeze at table height comes before the lift only (default: it lets go "
             "from the full squeeze, as before; see docs/investigations.md)"),
    "--eased-grip-depth-mm": dict(
        type=float, default=None,
        help="with --ease-grip: how far inside the box faces the hands relax to before letting go "
             "(default 3, about 1.5 N on TOMM; negative: clear of the faces, no touch)"),
    "--guarded-close": dict(
        action="store_true",
        help="the demonstrator reaches a pre-grasp pose fixed on the table, whatever the box and "
             "its position, and closes each hand until it touches the face, so that the close ends "
             "at a touch the hand senses (default: it reaches the box's faces from their true pose)"),
    "--close-hesitation-steps": dict(
        type=float, default=0.0,
        help="with --guarded-close: each hand waits up to this many control steps before its close "
             "and stops up to as long part-way through it, each pause drawn on its own (default 0: "
             "no pauses; at most 10)"),
    "--squeeze-by-force": dict(
        action="store_true",
        help="with --guarded-close: from the touch until the set-down box has settled, each hand "
             "presses by how far its palm's force is from the plan's, step by step, so the squeeze "
             "ends at a felt force (default: at the plan's depth past the touch)"),
    "--squeeze-overpress-mm": dict(
        type=float, default=0.0,
        help="with --squeeze-by-force: push both hands up to this far past their squeeze four times "
             "per episode, 1-3 steps each, in the command sent only; the recorded command stays the "
             "regulator's, which backs off (default 0: never; at most 20)"),
    "--placement-jitter-mm": dict(
        type=float, default=None,
        help="place each demonstration's box up to this far from its table mark, uniform on each "
             "horizontal axis (default 5, as the evaluation places it; at most 50)"),
    "--demos-per-condition": dict(
        type=int, default=None,
        help="demonstrations of each condition (default 4, the paper's: 24 TOMM / 48 AIREC episodes; "
             f"at most {MAX_DEMOS_PER_CONDITION})"),
    "--squeeze-depth-mm": dict(
        type=float, nargs=2, default=None, metavar=("LOW", "HIGH"),
        help="the demonstrator squeezes each box this far past its faces, drawn per episode "
             "(default: its own range, TOMM 14-24 mm, AIREC 20-30 mm)"),
    "--stay-after-release": dict(
        action="store_true",
        help="after letting go, the demonstrator's opened hands stay beside the put-back box to the "
             "episode's end, so that the arms are home only at the start and no demonstration "
             "retraces the reach back there (default: it takes them home, as before)"),
}


def _dest(flag: str) -> str:
    return flag.removeprefix("--").replace("-", "_")


DEMONSTRATION_DEFAULTS: dict[str, object] = {
    _dest(flag): keywords.get("default", False) for flag, keywords in DEMONSTRATION_FLAGS.items()}
"""The `DEMONSTRATION_FLAGS` as argparse leaves them when not given, keyed by their argparse names."""


def add_demonstration_arguments(parser: argparse.ArgumentParser, passed_on: bool = False) -> None:
    """The `DEMONSTRATION_FLAGS` on `parser`; `passed_on`: for a command that records its dataset through
    collect (`reproduce`), whose folder recorded with other values is refused, as its help then says."""
    for flag, keywords in DEMONSTRATION_FLAGS.items():
        if passed_on:
            keywords = keywords | {"help": f"record with `lerobot-hdpl collect {flag}`: {keywords['help']}; "
                                           "a folder recorded otherwise is refused"}
        parser.add_argument(flag, **keywords)


def demonstration_options(args: argparse.Namespace) -> dict[str, object]:
    """The `DEMONSTRATION_FLAGS`' values in `args`, keyed by their argparse names."""
    return {name: getattr(args, name) for name in DEMONSTRATION_DEFAULTS}


def demonstration_flags(options: dict[str, object]) -> list[str]:
    """collect's command-line flags for the `options` (`demonstration_options`) that are not their
    defaults, in `DEMONSTRATION_FLAGS`' order; an option missing from `options` is its default."""
    flags: list[str] = []
    # DEMONSTRATION_DEFAULTS is built from DEMONSTRATION_FLAGS in its order; strict catches a table edited apart.
    pairs = zip(DEMONSTRATION_FLAGS.items(), DEMONSTRATION_DEFAULTS.items(), strict=True)
    for (flag, keywords), (name, default) in pairs:
        value = options.get(name, default)
        if value == default:
            continue
        if keywords.get("action") == "store_true":
            flags.append(flag)
        else:
            flags += [flag, *map(str, value if keywords.get("nargs") else [value])]
    return flags


def demonstrator_env_kwargs(options: dict[str, object]) -> dict[str, object]:
    """The demonstrator's part of the `options` (`demonstration_options`, or any mapping with those
    names) as the sim env and its robot config take them, lengths in metres: what collect records
    with and `python -m lerobot_hdpl.envs.rollout` checks. `--command-noise` is sent beside the plan,
    not part of it, and `--demos-per-condition` is the protocol's, so neither is here; a ValueError
    naming `--squeeze-depth-mm` for a range the env refuses."""
    return dict(ease_grip=bool(options["ease_grip"]),
                eased_grip_depth_m=metres(options["eased_grip_depth_mm"]),
                guarded_close=bool(options["guarded_close"]),
                close_hesitation_steps=options["close_hesitation_steps"],
                squeeze_by_force=bool(options["squeeze_by_force"]),
                squeeze_overpress_m=metres(options["squeeze_overpress_mm"]),
                position_jitter_m=metres(options["placement_jitter_mm"]),
                squeeze_depth_m=squeeze_depth_m(options["squeeze_depth_mm"]),
                stay_after_release=bool(options["stay_after_release"]))


RECORDED_AS = {"position_jitter_m": "placement_jitter_m"}
"""The sim's settings that the protocol record names otherwise (after collect's flag)."""


def demonstrator_record(options: dict[str, object]) -> dict[str, object]:
    """The demonstrator's settings as the protocol record (`meta/hdpl_protocol.json`) keeps them: the
    sim's (`demonstrator_env_kwargs`) and the DART noise, a length not asked for as the value the
    recording then uses (`RECORD_DEFAULTS`), so that a resume asking for it by value matches."""
    fields: dict[str, object] = {"command_noise": options["command_noise"]}
    for name, value in demonstrator_env_kwargs(options).items():
        name = RECORDED_AS.get(name, name)
        fields[name] = RECORD_DEFAULTS[name] if value is None else value
    return fields


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--robot", choices=sorted(PROTOCOLS), required=True, help="which robot's protocol")
    parser.add_argument("--root", required=True, help="dataset folder (created; resumed if it holds this protocol)")
    parser.add_argument("--repo-id", default=None, help="dataset repo id 'owner/name' (default hdpl/<robot>_box_lift)")
    parser.add_argument("--seed", type=int, default=0, help="seed of episode 0; episode i uses seed + i")
    parser.add_argument("--episodes", type=int, default=None,
                        help="record only the first N episodes of the protocol (default: all)")
    parser.add_argument("--storage", choices=["video", "png"], default=DEFAULT_STORAGE,
                        help="camera frames as mp4 video or PNG inside the parquet files")
    parser.add_argument("--max-retries", type=int, default=3,
                        help="re-run a demonstration that does not succeed up to this many times")
    add_demonstration_arguments(parser)
    parser.add_argument("--push", action="store_true", help="push the finished dataset to the Hub")
    parser.add_argument("--private", action="store_true", help="with --push: a private repo")
    parser.add_argument("--checkpoint-every", type=int, default=4,
                        help="make the dataset durable against a hard kill every N episodes (Ctrl-C, "
                             "SIGTERM and errors keep every finished episode regardless)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")


class CollectError(RuntimeError):
    """A problem with the arguments or the target folder, reported without a traceback."""


def _episode_plan(protocol: Protocol, seed: int, n: int) -> list[dict]:
    return [
        {"episode_index": i, "condition_index": i // protocol.demos_per_condition,
         "repetition": i % protocol.demos_per_condition, "base_seed": seed + i}
        for i in range(n)
    ]


def _object_names(robot) -> list[str]:
    """Object names in condition order (the env's `taught` task), for condition.object_index."""
    env = robot.unwrapped
    try:
        from lerobot_hdpl.envs import conditions

        conds = conditions(robot.family, "taught")
        objects = [c["object"] if isinstance(c, dict) else c.object for c in conds]
    except (ImportError, AttributeError, TypeError):
        objects = [c.object for c in env._conditions]
    return list(dict.fromkeys(objects))


def _features(robot, use_videos: bool, objects: list[str]) -> dict:
    from lerobot_hdpl.datasets.validation import robot_dataset_features

    features = robot_dataset_features(robot, use_videos)
    features["condition.object_index"] = {"dtype": "int64", "shape": (1,), "names": ["object_index"]}
    features["condition.width_m"] = {"dtype": "float32", "shape": (1,), "names": ["width_m"]}
    features["condition.position_index"] = {"dtype": "int64", "shape": (1,), "names": ["position_index"]}
    features["condition.repetition"] = {"dtype": "int64", "shape": (1,), "names": ["repetition"]}
    return features


def protocol_for(robot: str, demos_per_condition: int | None = None) -> Protocol:
    """`robot`'s protocol, with `demos_per_condition` demonstrations of each condition where given (None:
    the paper's 4); a ValueError naming `--demos-per-condition` for a count outside 1..MAX_DEMOS_PER_CONDITION."""
    protocol = PROTOCOLS[robot]
    if demos_per_condition is None:
        return protocol
    if not 1 <= demos_per_condition <= MAX_DEMOS_PER_CONDITION:
        raise ValueError(f"--demos-per-condition must be 1..{MAX_DEMOS_PER_CONDITION}, got {demos_per_condition}")
    return dataclasses.replace(protocol, demos_per_condition=demos_per_condition)


def protocol_note(protocol: Protocol) -> str:
    """The dataset card's line on a protocol that differs from the paper's count ("" where it does not)."""
    paper = PROTOCOLS[protocol.family]
    if protocol.demos_per_condition == paper.demos_per_condition:
        return ""
    return (f"This recording departs from the protocol above: {protocol.demos_per_condition} demonstrations per "
            f"condition, {protocol.n_episodes} episodes (the paper: {paper.demos_per_condition}, {paper.n_episodes}).")


def task_string(condition: dict) -> str:
    name = condition["object"].replace("_", " ")
    return f"Lift the {name} box with both hands (position {condition['position_index']})"


def _write_json_atomic(path: Path, data: dict) -> None:
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=2))
    os.replace(tmp, path)


CHECKPOINT_DIR = ".hdpl_checkpoint"


def _manifest(root: Path) -> dict[str, int]:
    """Size of every dataset file LeRobot wrote (data, videos, meta), by relative path."""
    out = {}
    for top in ("data", "videos", "meta"):
        for p in sorted((root / top).rglob("*")) if (root / top).exists() else []:
            if p.is_file() and p.name != PROTOCOL_FILE and not p.name.endswith(".tmp"):
                out[str(p.relative_to(root))] = p.stat().st_size
    return out


def _checkpoint(root: Path, record: dict) -> None:
    """Record a finalized state that a later run can return to after a hard kill.

    The meta/ files are copied to `.hdpl_checkpoint/<episodes>/` *before* the sidecar names
    that copy, and the sidecar is replaced atomically, so at every instant the sidecar points
    to a complete copy. Files LeRobot writes after a resume go to new data/video files (it
    never appends to a finalized file), so returning to a checkpoint is: delete the newer
    files, put meta/ back.
    """
    n = len(record["episodes"])
    snap = root / CHECKPOINT_DIR / str(n)
    if snap.exists():
        shutil.rmtree(snap)
    shutil.copytree(root / "meta", snap / "meta", ignore=shutil.ignore_patterns(PROTOCOL_FILE, "*.tmp"))
    record["checkpoint"] = {"episodes": n, "snapshot": str(snap.relative_to(root)), "files": _manifest(root)}
    _write_json_atomic(root / "meta" / PROTOCOL_FILE, record)
    for old in (root / CHECKPOINT_DIR).iterdir():
        if old.name != str(n):
            shutil.rmtree(old, ignore_errors=True)


def _matches_checkpoint(root: Path, record: dict) -> bool:
    ckpt = record.get("checkpoint")
    return ckpt is None or _manifest(root) == ckpt["files"]


def _restore_checkpoint(root: Path, record: dict) -> None:
    """Return the folder to the sidecar's checkpoint: drop newer files, restore meta/."""
    ckpt = record["checkpoint"]
    keep = ckpt["files"]
    for top in ("data", "videos", "images"):
        for p in sorted((root / top).rglob("*"), reverse=True) if (root / top).exists() else []:
            rel = str(p.relative_to(root))
            if p.is_file() and rel not in keep:
                p.unlink()
            elif p.is_dir() and not any(p.iterdir()):
                p.rmdir()
    for rel, size in keep.items():
        if not rel.startswith("meta/") and (not (root / rel).is_file() or (root / rel).stat().st_size != size):
            raise CollectError(f"{root}: {rel} changed after the last checkpoint; cannot recover this folder")
    snap = root / ckpt["snapshot"] / "meta"
    for p in (root / "meta").iterdir():
        if p.name == PROTOCOL_FILE:
            continue
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    shutil.copytree(snap, root / "meta", dirs_exist_ok=True)
    record["episodes"] = record["episodes"][: ckpt["episodes"]]


class _Interrupted(BaseException):
    pass


def _raise_interrupted(signum, frame):  # SIGTERM -> the same clean stop as Ctrl-C
    raise _Interrupted()


_VIDEO_BACKEND: list[str] = []


def _writer_kwargs(use_videos: bool) -> dict:
    """Arguments for LeRobotDataset.create / resume.

    The video backend is probed once per process: LeRobot otherwise re-probes torchcodec (and
    logs its load failure) on every reopen, i.e. after every episode.
    """
    if not _VIDEO_BACKEND:
        from lerobot.utils.import_utils import get_safe_default_video_backend

        _VIDEO_BACKEND.append(get_safe_default_video_backend())
    kwargs = {"video_backend": _VIDEO_BACKEND[0]}
    if use_videos:
        kwargs.update(streaming_encoding=STREAMING_ENCODING)
    return kwargs


def _open_dataset(args, protocol: Protocol, repo_id: str, root: Path, robot, objects: list[str], use_videos: bool):
    """Create the dataset, or resume it when `root` holds this protocol; refuse anything else."""
    from lerobot.datasets import LeRobotDataset

    from lerobot_hdpl.datasets.validation import DatasetMismatch, check_features_match, describe_existing

    sidecar = root / "meta" / PROTOCOL_FILE
    expected = {"robot": protocol.family, "robot_type": protocol.robot_type, "seed": args.seed,
                "storage": args.storage, "repo_id": repo_id, "fps": FPS,
                "frames_per_episode": protocol.frames, "objects": objects,
                **demonstrator_record(demonstration_options(args)),
                "demos_per_condition": protocol.demos_per_condition}
    existing = describe_existing(root)
    if existing is None:
        if root.exists():
            root.rmdir()  # empty: LeRobotDataset.create wants to make it
        dataset = LeRobotDataset.create(repo_id, FPS, _features(robot, use_videos, objects), root=root,
                                        robot_type=protocol.robot_type, use_videos=use_videos,
                                        **_writer_kwargs(use_videos))
        record = {**expected, "episodes_planned": protocol.n_episodes, "episodes": []}
        _checkpoint(root, record)
        return dataset, record
    if not sidecar.is_file():
        raise CollectError(f"{existing}, not recorded by `lerobot-hdpl collect`; choose another --root")
    record = json.loads(sidecar.read_text())
    differ = {k: (record.get(k, RECORD_DEFAULTS.get(k)), v) for k, v in expected.items()
              if record.get(k, RECORD_DEFAULTS.get(k)) != v}
    if differ:
        lines = "\n".join(f"  {k}: folder has {a!r}, this command asks for {b!r}" for k, (a, b) in differ.items())
        raise CollectError(f"{root} holds a protocol recording made with other arguments:\n{lines}\n"
                           "Run with the same arguments to resume, or choose another --root.")
    if not _matches_checkpoint(root, record):
        # a hard kill (or power loss) hit while an episode was being written: go back to the
        # last finished episode
        _restore_checkpoint(root, record)
        logger.warning("recovered %s to its last checkpoint (%d episodes)", root, len(record["episodes"]))
        print(f"recovered {root} to its last finished episode ({len(record['episodes'])} episodes)",
              file=sys.stderr)
    try:
        dataset = LeRobotDataset.resume(repo_id, root=root, **_writer_kwargs(use_videos))
    except Exception as exc:
        raise CollectError(f"{root} holds a dataset that cannot be reopened for resuming: {exc}") from exc
    try:
        check_features_match(dataset.meta.features, _features(robot, use_videos, objects), str(root))
    except DatasetMismatch as exc:
        raise CollectError(str(exc)) from exc
    saved = dataset.meta.total_episodes
    # the sidecar is written after each saved episode; trust the dataset for the count
    record["episodes"] = record["episodes"][:saved]
    if len(record["episodes"]) != saved:
        raise CollectError(f"{root}: the dataset has {saved} episodes but {sidecar.name} lists "
                           f"{len(record['episodes'])}; the folder was edited by something else")
    return dataset, record


def _record_episode(dataset, robot, teleop, plan: dict, protocol: Protocol, objects: list[str], seed: int,
                    command_noise: float = 0.0) -> dict:
    """Reset to the planned condition and record `protocol.frames` frames; returns the outcome.

    With `command_noise` > 0 the robot is sent each command plus `CommandNoise` drawn from `seed`,
    and the frame stores the teleoperator's clean command: the recorded action is the one that
    leads back from where the noise put the arms (DART). A sim recording over-presses
    (`squeeze_overpress_m`) adds `robot.expert_overpress()` to the command sent in the same way."""
    from lerobot.utils.constants import ACTION, OBS_STR
    from lerobot.utils.feature_utils import build_dataset_frame

    from lerobot_hdpl.envs.expert import CommandNoise

    robot.reset_episode(seed=seed, options={"condition_index": plan["condition_index"],
                                             "repetition": plan["repetition"]})
    condition = dict(robot.last_info["condition"])
    task = task_string(condition)
    constant = {
        "condition.object_index": np.array([objects.index(condition["object"])], dtype=np.int64),
        "condition.width_m": np.array([condition["width_m"]], dtype=np.float32),
        "condition.position_index": np.array([condition["position_index"]], dtype=np.int64),
        "condition.repetition": np.array([condition["repetition"]], dtype=np.int64),
    }
    wander = CommandNoise.for_episode(command_noise, len(robot.action_features), seed)
    for _ in range(protocol.frames):
        obs = robot.get_observation()
        action = teleop.get_action()
        if wander is None:
            sent = action
        else:
            sent = dict(zip(action, wander(np.array(list(action.values()), dtype=np.float64)).tolist(), strict=True))
        push = robot.expert_overpress()  # collect drives a sim robot: None unless it over-presses
        if push is not None:
            sent = {name: value + push[name] for name, value in sent.items()}
        robot.send_action(sent)  # after an early end the env holds still; length stays fixed
        frame = {**build_dataset_frame(dataset.features, obs, prefix=OBS_STR),
                 **build_dataset_frame(dataset.features, action, prefix=ACTION), **constant, "task": task}
        dataset.add_frame(frame)
    return {"condition": condition, "task": task, "outcome": robot.last_info.get("outcome"),
            "max_force_n": float(robot.last_info.get("max_force_n", float("nan")))}


def collect(args) -> int:
    from lerobot.datasets import LeRobotDataset
    from lerobot.robots.utils import make_robot_from_config
    from lerobot.teleoperators.utils import make_teleoperator_from_config
    from tqdm import tqdm

    import lerobot_hdpl  # noqa: F401  (registers robots and teleoperators)
    from lerobot_hdpl.datasets.hub import validate_repo_id, write_card
    from lerobot_hdpl.envs import ENVS
    from lerobot_hdpl.envs.box_lift import (MAX_SQUEEZE_OVERPRESS_M, checked_close_hesitation,
                                           checked_eased_grip_depth, checked_position_jitter,
                                           checked_squeeze_overpress)
    from lerobot_hdpl.envs.expert import check_command_noise_std
    from lerobot_hdpl.robots import AirecSimConfig, TommSimConfig
    from lerobot_hdpl.teleoperators import BimanualScriptedConfig

    try:
        protocol = protocol_for(args.robot, args.demos_per_condition)
    except ValueError as exc:
        raise CollectError(str(exc)) from None
    repo_id = args.repo_id or default_repo_id(args.robot)
    try:
        validate_repo_id(repo_id)
    except ValueError as exc:
        raise CollectError(str(exc)) from exc
    n_episodes = protocol.n_episodes if args.episodes is None else args.episodes
    try:
        check_command_noise_std(args.command_noise)  # before the sim starts: nothing is created
    except ValueError:
        raise CollectError(f"--command-noise must be a finite number >= 0, got {args.command_noise}") from None
    # checked by flag name before the sim starts; the sim gets it through demonstrator_env_kwargs,
    # None unless asked (it refuses a depth without --ease-grip)
    asked_eased_grip_depth_m = metres(args.eased_grip_depth_mm)
    if asked_eased_grip_depth_m is not None:
        if not args.ease_grip:
            raise CollectError("--eased-grip-depth-mm sets the depth of the eased grip: it needs --ease-grip")
        try:
            checked_eased_grip_depth(asked_eased_grip_depth_m, ease_grip=True)
        except ValueError as exc:
            raise CollectError(f"--eased-grip-depth-mm: {exc}") from None
    # asked of the robot, as the env asks, but before the sim starts: nothing is created (the
    # placement jitter below likewise)
    robot_cls = ENVS[args.robot].robot_cls
    if args.guarded_close and not robot_cls.supports_guarded_close:
        raise CollectError(f"--guarded-close: {args.robot}'s demonstrator has no guarded close")
    refinements = [flag for flag, asked in (("--close-hesitation-steps", args.close_hesitation_steps),
                                            ("--squeeze-by-force", args.squeeze_by_force),
                                            ("--squeeze-overpress-mm", args.squeeze_overpress_mm)) if asked]
    if refinements and not robot_cls.supports_close_refinements:
        raise CollectError(f"{', '.join(refinements)}: only TOMM's guarded close hesitates and squeezes by force "
                           f"(its palm force sensor), not {args.robot}'s")
    if args.close_hesitation_steps and not args.guarded_close:
        raise CollectError("--close-hesitation-steps pauses the guarded close: it needs --guarded-close")
    if args.squeeze_by_force and not args.guarded_close:
        raise CollectError("--squeeze-by-force presses from the guarded close's touch: it needs --guarded-close")
    if args.squeeze_overpress_mm and not args.squeeze_by_force:
        raise CollectError("--squeeze-overpress-mm pushes past the squeeze by force: it needs --squeeze-by-force")
    asked_overpress_m = metres(args.squeeze_overpress_mm)
    try:
        checked_squeeze_overpress(asked_overpress_m, args.squeeze_by_force)
    except ValueError as exc:
        raise CollectError(f"--squeeze-overpress-mm (in mm, at most {MAX_SQUEEZE_OVERPRESS_M * 1000:g}): {exc}") from None
    try:
        checked_close_hesitation(args.close_hesitation_steps, args.guarded_close)
    except ValueError as exc:
        raise CollectError(f"--close-hesitation-steps: {exc}") from None
    asked_jitter_m = metres(args.placement_jitter_mm)
    if asked_jitter_m is not None:
        try:
            checked_position_jitter(asked_jitter_m)
        except ValueError as exc:
            raise CollectError(f"--placement-jitter-mm: {exc}") from None
    try:  # the sim's settings, once; a bad --squeeze-depth-mm is refused here by name
        demonstrator = demonstrator_env_kwargs(demonstration_options(args))
    except ValueError as exc:
        raise CollectError(str(exc)) from None
    if args.checkpoint_every < 1:
        raise CollectError(f"--checkpoint-every must be at least 1, got {args.checkpoint_every}")
    if not 1 <= n_episodes <= protocol.n_episodes:
        raise CollectError(f"--episodes must be 1..{protocol.n_episodes} for {args.robot}, got {n_episodes}")
    root = Path(args.root).expanduser().resolve()
    use_videos = args.storage == "video"

    robot_id = f"hdpl_collect_{os.getpid()}_{args.robot}"
    config_cls = TommSimConfig if args.robot == "tomm" else AirecSimConfig
    robot = make_robot_from_config(config_cls(id=robot_id, task="taught", seed=args.seed, auto_reset=False,
                                                  **demonstrator))
    teleop = make_teleoperator_from_config(BimanualScriptedConfig(robot_id=robot_id, family=protocol.family))
    robot.connect()
    teleop.connect()
    try:
        env = robot.unwrapped
        if env.n_conditions != protocol.n_conditions or env.episode_steps != protocol.frames:
            raise CollectError(f"the {args.robot} sim has {env.n_conditions} taught conditions and "
                               f"{env.episode_steps}-step episodes; the protocol needs "
                               f"{protocol.n_conditions} and {protocol.frames}")
        objects = _object_names(robot)
        dataset, record = _open_dataset(args, protocol, repo_id, root, robot, objects, use_videos)
    except BaseException:
        teleop.disconnect()
        robot.disconnect()
        raise
    sidecar = root / "meta" / PROTOCOL_FILE
    done = dataset.meta.total_episodes
    plan = _episode_plan(protocol, args.seed, n_episodes)
    if done:
        logger.info("resuming %s after %d finished episodes", root, done)
        _checkpoint(root, record)  # the folder is finalized now: a safe point to return to
    previous_sigterm = signal.signal(signal.SIGTERM, _raise_interrupted)
    bar = tqdm(total=n_episodes, initial=min(done, n_episodes), desc=f"collect {args.robot}", unit="ep",
               disable=args.no_progress, file=sys.stderr)
    interrupted = False
    start = time.perf_counter()
    try:
        for item in plan[done:]:
            for attempt in range(args.max_retries + 1):
                seed = item["base_seed"] + RETRY_SEED_STRIDE * attempt
                result = _record_episode(dataset, robot, teleop, item, protocol, objects, seed, args.command_noise)
                if result["outcome"] == "success" or attempt == args.max_retries:
                    break
                logger.warning("episode %d seed %d ended %s; retrying", item["episode_index"], seed, result["outcome"])
                dataset.clear_episode_buffer()
            if result["outcome"] != "success":
                logger.warning("episode %d kept although it ended %s after %d retries",
                               item["episode_index"], result["outcome"], args.max_retries)
            dataset.save_episode()
            record["episodes"].append({**item, "seed": seed, "retries": attempt, **result})
            bar.update(1)
            bar.set_postfix_str(f"{result['condition']['object']} p{result['condition']['position_index']} "
                                f"{result['outcome']}")
            last = item["episode_index"] + 1 == n_episodes
            if len(record["episodes"]) % args.checkpoint_every == 0 and not last:
                # durable against a hard kill: finalize, checkpoint, reopen (LeRobot resume)
                dataset.finalize()
                _checkpoint(root, record)
                dataset = LeRobotDataset.resume(repo_id, root=root, **_writer_kwargs(use_videos))
    except (KeyboardInterrupt, _Interrupted):
        interrupted = True
    finally:
        bar.close()
        signal.signal(signal.SIGTERM, previous_sigterm)
        if dataset.has_pending_frames():
            dataset.clear_episode_buffer()  # the unfinished episode is dropped, never half-saved
        dataset.finalize()
        if dataset.meta.total_episodes == len(record["episodes"]):
            _checkpoint(root, record)  # Ctrl-C, SIGTERM, an error: every finished episode is kept
        teleop.disconnect()
        robot.disconnect()

    kept = len(record["episodes"])
    if interrupted:
        print(f"interrupted: {kept} finished episodes kept in {root}; run the same command again to resume",
              file=sys.stderr)
        return 130
    elapsed = time.perf_counter() - start
    if kept == protocol.n_episodes or kept == n_episodes:
        # complete: nothing to recover to (a later run that extends it checkpoints first)
        record.pop("checkpoint", None)
        _write_json_atomic(sidecar, record)
        shutil.rmtree(root / CHECKPOINT_DIR, ignore_errors=True)
    final = LeRobotDataset(repo_id, root=root)
    card_note = protocol_note(protocol)  # the same card written here and pushed below
    write_card(final, protocol.family, extra=card_note)
    outcomes = {}
    for ep in record["episodes"]:
        outcomes[ep["outcome"]] = outcomes.get(ep["outcome"], 0) + 1
    print(f"{root}: {final.num_episodes} episodes, {final.num_frames} frames ({args.storage}); "
          f"outcomes {outcomes}; {elapsed:.1f} s this run")
    if args.push:
        from lerobot_hdpl.datasets.hub import push_dataset

        push_dataset(final, protocol.family, private=args.private or None, extra=card_note)
    return 0


def run(args) -> int:
    try:
        return collect(args)
    except CollectError as exc:
        print(f"lerobot-hdpl collect: error: {exc}", file=sys.stderr)
        return 2


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="lerobot-hdpl collect", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    add_arguments(parser)
    return run(parser.parse_args(argv))


if __name__ == "__main__":
    sys.exit(main())

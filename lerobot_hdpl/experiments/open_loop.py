"""`lerobot-hdpl open-loop`: a SARNN checkpoint fed recorded episodes, side by side (teacher forcing).

    lerobot-hdpl open-loop --policy CKPT --dataset ROOT [--episodes 0 12 24] [--out DIR]

Each recorded frame goes through the checkpoint's pre-processor, `select_action` and
post-processor in order, as in closed loop, but the next input is the recorded frame, never what
the command would have led to. So the errors are the model's alone, not a drift it built up.

Per side (left / right), averaged over the episodes:
- `command_error`: mean |predicted - recorded command|, in the action's units (rad or m);
- `motion_error` / `touch_error`: mean |predicted - recorded| next motion and touch state, in the
  model's [0, 1] units;
- `point_error`: mean |predicted - encoded| next attention point, in image widths;
- `point_steps`: each attention point's mean distance moved per step (image widths). A point
  that jumps between two places in the image moves far more per step than the arm it watches:
  a flickering attention point, which the side's LSTM reads as input.

Writes open_loop.json and one open_loop_episode_<N>.png per episode (the commands of one joint per
side, predicted against recorded, and every attention point's x and y over the episode).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lerobot_hdpl.datasets.validation import recorded_episodes
from lerobot_hdpl.experiments.closed_loop import load_policy
from lerobot_hdpl.experiments.plots import PALETTE, hstack, line_plot, save_png, vstack
from lerobot_hdpl.policies.sarnn.core import to_unit_range
from lerobot_hdpl.robots.names import SIDES  # the feature names' side prefixes


@dataclass
class OpenLoopEpisode:
    """One recorded episode run through a policy with teacher forcing."""

    episode: int
    state_names: list[str]
    action_names: list[str]
    recorded_action: np.ndarray  # (T, A), the action's units
    predicted_action: np.ndarray  # (T, A): the policy's command at step t, post-processed
    measured_state: np.ndarray  # (T, S) in the model's [0, 1] units
    trace: dict[str, np.ndarray]  # (T, ...) per key: state_pred (for t + 1), <side>_points, <side>_points_pred


def point_steps(points: np.ndarray) -> np.ndarray:
    """Mean distance (k,) each of points (T, k, 2) moves from one step to the next."""
    return np.linalg.norm(np.diff(points, axis=0), axis=-1).mean(axis=0)


def side_errors(run: OpenLoopEpisode) -> dict[str, dict[str, object]]:
    """Per side: command, next-motion, next-touch and next-point errors, and each point's step length."""
    predicted_next, recorded_next = run.trace["state_pred"][:-1], run.measured_state[1:]
    errors: dict[str, dict[str, object]] = {}
    for side in SIDES:
        mine = [i for i, n in enumerate(run.action_names) if n.startswith(f"{side}_")]
        # The motion entries of the state are the ones the robot is commanded; the rest is touch.
        motion = [i for i, n in enumerate(run.state_names) if n.startswith(f"{side}_") and n in run.action_names]
        touch = [i for i, n in enumerate(run.state_names) if n.startswith(f"{side}_") and n not in run.action_names]
        points, predicted_points = run.trace[f"{side}_points"], run.trace[f"{side}_points_pred"]
        errors[side] = {
            "command_error": float(np.abs(run.predicted_action[:, mine] - run.recorded_action[:, mine]).mean()),
            "motion_error": float(np.abs(predicted_next[:, motion] - recorded_next[:, motion]).mean()),
            "touch_error": float(np.abs(predicted_next[:, touch] - recorded_next[:, touch]).mean()) if touch else None,
            "point_error": float(np.linalg.norm(predicted_points[:-1] - points[1:], axis=-1).mean()),
            "point_steps": point_steps(points).round(5).tolist(),
        }
    return errors


def mean_errors(episodes: list[dict[str, object]]) -> dict[str, object]:
    """One side's `side_errors` averaged over episodes (point steps point by point)."""
    mean: dict[str, object] = {}
    for key, first in episodes[0].items():
        if first is None:
            mean[key] = None
        elif isinstance(first, list):
            mean[key] = np.mean([e[key] for e in episodes], axis=0).round(5).tolist()
        else:
            mean[key] = float(np.mean([e[key] for e in episodes]))
    return mean


@torch.no_grad()
def teacher_forced_episode(policy, preprocessor, postprocessor, dataset, episode: int) -> OpenLoopEpisode:
    """Feed one recorded episode of `dataset` (a LeRobotDataset) through the policy, frame by frame."""
    from lerobot.utils.constants import ACTION, OBS_STATE

    features = dataset.meta.features
    camera_keys = [key for key in features if key.startswith("observation.images.")]
    # Positions in the loaded frames (a dataset loaded with some episodes numbers only those).
    rows = np.flatnonzero(np.asarray(dataset.hf_dataset["episode_index"]) == episode)
    policy.reset()
    policy.record_trace = True
    recorded, predicted, measured = [], [], []
    for row in rows:
        item = dataset[int(row)]
        batch = {key: item[key].unsqueeze(0) for key in (OBS_STATE, *camera_keys)}
        batch["task"] = [item["task"]]
        batch = preprocessor(batch)
        predicted.append(postprocessor(policy.select_action(batch))[0].numpy())
        recorded.append(item[ACTION].numpy())
        measured.append(to_unit_range(batch[OBS_STATE][0]).numpy())  # the model's own [0, 1] units
    trace = {key: value[:, 0].float().numpy() for key, value in policy.stacked_trace().items()}
    policy.record_trace = False
    return OpenLoopEpisode(episode, list(features[OBS_STATE]["names"]), list(features[ACTION]["names"]),
                           np.stack(recorded), np.stack(predicted), np.stack(measured), trace)


def figure(run: OpenLoopEpisode) -> np.ndarray:
    """One joint's commands per side (predicted against recorded) above each side's attention points' x and y."""
    t = np.arange(len(run.recorded_action))
    rows = []
    command_panels = []
    for side in SIDES:
        name = next(n for n in run.action_names if n.startswith(f"{side}_"))
        j = run.action_names.index(name)
        command_panels.append(line_plot(
            [(t, run.predicted_action[:, j], "predicted", PALETTE[0], False),
             (t, run.recorded_action[:, j], "recorded", PALETTE[3], True)],
            f"{side}: {name} command, episode {run.episode}"))
    rows.append(hstack(command_panels))
    for axis, axis_name in ((0, "x"), (1, "y")):
        panels = []
        for side in SIDES:
            points = run.trace[f"{side}_points"]
            steps = point_steps(points)
            series = [(t, points[:, k, axis], f"point {k}: {steps[k]:.3f}/step", PALETTE[k % len(PALETTE)], False)
                      for k in range(points.shape[1])]
            panels.append(line_plot(series, f"{side} image: attention points' {axis_name}", y_range=(0.0, 1.0)))
        rows.append(hstack(panels))
    return vstack(rows)


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", type=Path, required=True, help="SARNN checkpoint (pretrained_model folder)")
    parser.add_argument("--dataset", type=Path, required=True, help="local LeRobotDataset folder (its root)")
    parser.add_argument("--episodes", type=int, nargs="+", default=[0], help="recorded episodes to run")
    parser.add_argument("--out", type=Path, default=Path("outputs/open_loop"), help="output folder")


def run(args: argparse.Namespace) -> int:
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    total = recorded_episodes(args.dataset)
    if total is None:
        raise FileNotFoundError(f"--dataset {args.dataset} is not a LeRobotDataset folder (no meta/info.json)")
    missing = sorted(set(args.episodes) - set(range(total)))
    if missing:
        raise ValueError(f"--episodes {missing} not in {args.dataset}, which has episodes 0-{total - 1}")
    policy, pre, post = load_policy(args.policy)
    if not hasattr(policy, "stacked_trace"):
        raise ValueError(f"--policy {args.policy} is a {policy.config.type} checkpoint; open-loop reads SARNN traces")
    # revision="main": a local folder has no Hub tags to resolve (offline).
    dataset = LeRobotDataset(f"local/{args.dataset.name}", root=args.dataset, episodes=args.episodes, revision="main")
    per_episode = {}
    for episode in args.episodes:
        recorded = teacher_forced_episode(policy, pre, post, dataset, episode)
        per_episode[episode] = side_errors(recorded)
        save_png(args.out / f"open_loop_episode_{episode}.png", figure(recorded))
        summary = ", ".join(f"{side} {per_episode[episode][side]['command_error']:.4f}" for side in SIDES)
        print(f"[open-loop] episode {episode}: mean command error {summary}", flush=True)
    mean = {side: mean_errors([errors[side] for errors in per_episode.values()]) for side in SIDES}
    result = {"policy": str(args.policy), "dataset": str(args.dataset), "mean": mean,
              "episodes": {str(e): errors for e, errors in per_episode.items()}}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "open_loop.json").write_text(json.dumps(result, indent=2))
    for side in SIDES:
        scalars = ", ".join(f"{k} {v:.4f}" for k, v in mean[side].items() if isinstance(v, float))
        print(f"[open-loop] {side}: {scalars}, point steps {mean[side]['point_steps']}")
    print(f"[open-loop] {args.out / 'open_loop.json'}")
    return 0

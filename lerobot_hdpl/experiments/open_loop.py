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

When the episodes stand the box at more than one table position (their conditions in the dataset's
meta/hdpl_protocol.json), `box_following` asks per side, step by step, of the command the
demonstrations move most with the box (TOMM: the hand's sideways position):
- `predicted_gain` / `recorded_gain`: its slope on where the box stands, over the episodes
  (action units per metre; TOMM's demonstrations reach 1 as the palms arrive);
- `predicted_departure_gain` / `recorded_departure_gain`: the same slope of the command's departure
  from the measured position (command minus measured), summed over the steps so far. Under teacher
  forcing the measured position already follows the box, so a command gain near 1 comes free; the
  departures are the model's own part, the steps closed loop adds up. A sum near the recorded one:
  the model's own steps would follow the box; near 0 or below: they pull back to the demonstrations'
  mean path, whatever the measured position says.
Run it over every episode (`--episodes $(seq 0 23)` for TOMM's 24) to have all positions.

Writes open_loop.json, one open_loop_episode_<N>.png per episode (the commands of one joint per
side, predicted against recorded, and every attention point's x and y over the episode) and, with
several positions, open_loop_box_following.png.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import torch

from lerobot_hdpl.datasets.collect import PROTOCOL_FILE
from lerobot_hdpl.datasets.validation import recorded_episodes
from lerobot_hdpl.experiments.closed_loop import load_policy
from lerobot_hdpl.experiments.plots import PALETTE, hstack, line_plot, save_png, vstack
from lerobot_hdpl.experiments.point_probe import per_step_slopes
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
    recorded_state: np.ndarray | None = None  # (T, S) in the state's units (rad or m), as recorded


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


def box_sideways_m(dataset_root: Path, episodes: list[int]) -> np.ndarray | None:
    """Each episode's box centre y (m; the robot's right is -y) at its condition's table position, from
    the dataset's protocol (nominal: without the reset's few-mm jitter); None without a protocol or
    when one of `episodes` is not in it (recorded later, by `lerobot-record`, with no condition)."""
    from lerobot_hdpl.envs.registry import robot_class

    path = Path(dataset_root) / "meta" / PROTOCOL_FILE
    if not path.is_file():
        return None
    protocol = json.loads(path.read_text())
    by_index = {e["episode_index"]: e["condition"] for e in protocol["episodes"]}
    if any(e not in by_index for e in episodes):
        return None
    tasks = robot_class(protocol["robot"]).conditions.values()
    positions = {(c.object, c.position_index): c.position[1] for task in tasks for c in task}
    return np.array([positions[by_index[e]["object"], by_index[e]["position_index"]] for e in episodes])


def _first_step_at(values: np.ndarray, share: float) -> int:
    """The first index where values (T,) reach `share` of their maximum (NaN ignored)."""
    return int(np.flatnonzero(np.nan_to_num(values) >= share * np.nanmax(values))[0])


def box_following(runs: list[OpenLoopEpisode], box_y_m: np.ndarray) -> dict[str, dict[str, object]] | None:
    """Per side, the command that moves most with the box in the recordings, and per step the gains
    the module docstring names; None with fewer than 3 episodes or the box at one position only."""
    if len(runs) < 3 or np.ptp(box_y_m) < 1e-9:
        return None
    steps = min(len(run.recorded_action) for run in runs)
    names = runs[0].action_names
    state_index = {name: i for i, name in enumerate(runs[0].state_names)}
    recorded = np.stack([run.recorded_action[:steps] for run in runs])  # (E, T, A)
    predicted = np.stack([run.predicted_action[:steps] for run in runs])
    measured = np.stack([run.recorded_state[:steps] for run in runs])  # (E, T, S)
    result = {}
    for side in SIDES:
        # Commands with a measured counterpart (the motion entries), so a departure is defined.
        mine = [j for j, n in enumerate(names) if n.startswith(f"{side}_") and n in state_index]
        if not mine:
            continue
        recorded_gain = per_step_slopes(box_y_m, recorded[:, :, mine])  # (T, len(mine))
        best = int(np.nanargmax(np.nanmax(np.abs(recorded_gain), axis=0)))
        j = mine[best]
        position = measured[:, :, state_index[names[j]]]
        result[side] = {
            "command": names[j],
            # The first step the recordings follow the box to 80% of their most: the reach has arrived.
            "arrival_step": _first_step_at(np.abs(recorded_gain[:, best]), 0.8),
            "recorded_gain": recorded_gain[:, best].round(4).tolist(),
            "predicted_gain": per_step_slopes(box_y_m, predicted[:, :, j]).round(4).tolist(),
            "recorded_departure_gain": np.cumsum(per_step_slopes(box_y_m, recorded[:, :, j] - position)).round(4).tolist(),
            "predicted_departure_gain": np.cumsum(per_step_slopes(box_y_m, predicted[:, :, j] - position)).round(4).tolist(),
        }
    return result


def box_following_figure(following: dict[str, dict[str, object]]) -> np.ndarray:
    """Per side: the command's gain on where the box stands, and its departures' summed gain."""
    panels = []
    for side, gains in following.items():
        t = np.arange(len(gains["recorded_gain"]))
        panels.append(vstack([
            line_plot([(t, np.array(gains["predicted_gain"]), "predicted", PALETTE[0], False),
                       (t, np.array(gains["recorded_gain"]), "recorded", PALETTE[3], True)],
                      f"{side}: {gains['command']} per m of box position"),
            line_plot([(t, np.array(gains["predicted_departure_gain"]), "predicted", PALETTE[0], False),
                       (t, np.array(gains["recorded_departure_gain"]), "recorded", PALETTE[3], True)],
                      f"{side}: command - measured, per m of box, summed"),
        ]))
    return hstack(panels)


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
    recorded, predicted, measured, raw_state = [], [], [], []
    for row in rows:
        item = dataset[int(row)]
        batch = {key: item[key].unsqueeze(0) for key in (OBS_STATE, *camera_keys)}
        batch["task"] = [item["task"]]
        batch = preprocessor(batch)
        predicted.append(postprocessor(policy.select_action(batch))[0].numpy())
        recorded.append(item[ACTION].numpy())
        raw_state.append(item[OBS_STATE].numpy())
        measured.append(to_unit_range(batch[OBS_STATE][0]).numpy())  # the model's own [0, 1] units
    trace = {key: value[:, 0].float().numpy() for key, value in policy.stacked_trace().items()}
    policy.record_trace = False
    return OpenLoopEpisode(episode, list(features[OBS_STATE]["names"]), list(features[ACTION]["names"]),
                           np.stack(recorded), np.stack(predicted), np.stack(measured), trace, np.stack(raw_state))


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
    per_episode, runs = {}, []
    for episode in args.episodes:
        recorded = teacher_forced_episode(policy, pre, post, dataset, episode)
        runs.append(recorded)
        per_episode[episode] = side_errors(recorded)
        save_png(args.out / f"open_loop_episode_{episode}.png", figure(recorded))
        summary = ", ".join(f"{side} {per_episode[episode][side]['command_error']:.4f}" for side in SIDES)
        print(f"[open-loop] episode {episode}: mean command error {summary}", flush=True)
    mean = {side: mean_errors([errors[side] for errors in per_episode.values()]) for side in SIDES}
    box_y_m = box_sideways_m(args.dataset, args.episodes)
    following = box_following(runs, box_y_m) if box_y_m is not None else None
    result = {"policy": str(args.policy), "dataset": str(args.dataset), "mean": mean,
              "episodes": {str(e): errors for e, errors in per_episode.items()},
              "box_y_m": None if box_y_m is None else box_y_m.tolist(), "box_following": following}
    args.out.mkdir(parents=True, exist_ok=True)
    if following:
        save_png(args.out / "open_loop_box_following.png", box_following_figure(following))
        for side, gains in following.items():
            t = gains["arrival_step"]
            print(f"[open-loop] {side}: {gains['command']} per m of box position at step {t} (the recordings' arrival), "
                  f"predicted {gains['predicted_gain'][t]:.2f} against recorded {gains['recorded_gain'][t]:.2f}; its "
                  f"departures from the measured position add up to {gains['predicted_departure_gain'][t]:.2f} by then "
                  f"(recorded {gains['recorded_departure_gain'][t]:.2f})")
    else:
        print("[open-loop] box_following: fewer than 3 episodes, the box at one table position, or no "
              f"{PROTOCOL_FILE} in the dataset listing every episode asked for; give --episodes recorded by "
              "`lerobot-hdpl collect` at several positions to compare them")
    (args.out / "open_loop.json").write_text(json.dumps(result, indent=2))
    for side in SIDES:
        scalars = ", ".join(f"{k} {v:.4f}" for k, v in mean[side].items() if isinstance(v, float))
        print(f"[open-loop] {side}: {scalars}, point steps {mean[side]['point_steps']}")
    print(f"[open-loop] {args.out / 'open_loop.json'}")
    return 0

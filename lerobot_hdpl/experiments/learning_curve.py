"""Closed-loop learning curves: every saved checkpoint of a run, evaluated like the final one.

The training loss of both SARNN policies flattens long before they succeed in closed loop, so the
loss says little about how far a run is from lifting the box. This evaluates each intermediate
save with the same `lerobot-eval`, conditions, trials and seed as the run's table, and writes
`learning_curve_<robot>.json` / `.png`: success over all conditions against training steps.

The same evaluation on trials of their own (seeds no table uses) picks the save the tables are made
from (`reproduce --validation-trials`): which save is best moves from run to run.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lerobot_hdpl.experiments.pipeline import checkpoint_id, evaluate
from lerobot_hdpl.experiments.tables import ConditionResult

GOAL_SUCCESS = 0.8
"""The reproduction's goal for the hierarchical policy (drawn as a dashed line)."""


@dataclass
class CurvePoint:
    """One saved checkpoint of one policy, evaluated on every condition."""

    policy: str
    step: int
    counts: dict[str, dict[str, int]]
    """Outcome counts per condition."""
    successes: int
    trials: int


def saved_checkpoints(run_dir: Path) -> list[tuple[int, Path]]:
    """(step, pretrained_model folder) of every numbered save of a lerobot-train run, by step."""
    saves = [c for c in (run_dir / "checkpoints").iterdir() if c.name.isdigit()]
    return sorted((int(c.name), c / "pretrained_model") for c in saves)


def evaluate_curve(policy: str, robot: str, run_dir: Path, tasks: tuple[str, ...], trials: int, seed: int,
                   out_dir: Path, final: list[ConditionResult], quiet: bool = False,
                   policy_overrides: dict[str, object] | None = None, final_checkpoint: Path | None = None,
                   label: str = "learning curve") -> list[CurvePoint]:
    """Evaluate each save of `run_dir` on `tasks` (resumable, with `policy_overrides` as lerobot-eval
    flags). `final` are the table's results, of `final_checkpoint` (default: the run's last save),
    reused for that save; `label` names the evaluations in the progress lines."""
    final_id = checkpoint_id(final_checkpoint or run_dir / "checkpoints" / "last" / "pretrained_model")
    table_rows = [r for r in final if r.policy == policy]
    points = []
    for step, pretrained in saved_checkpoints(run_dir):
        if table_rows and checkpoint_id(pretrained) == final_id:
            results = table_rows  # the run's table: evaluated already
        else:
            print(f"[reproduce] {robot}: {label}, {policy} at step {step}", flush=True)
            results = [evaluate(pretrained, robot, policy, task, trials, seed, out_dir / policy / f"{step:06d}" / task,
                                quiet=quiet, policy_overrides=policy_overrides) for task in tasks]
        points.append(CurvePoint(policy, step, {r.task: r.counts() for r in results},
                                 sum(r.counts()["success"] for r in results), sum(r.trials for r in results)))
    return points


def worst_condition_successes(point: CurvePoint) -> int:
    """Successes of the condition the save does worst on (0 with no conditions)."""
    return min((counts["success"] for counts in point.counts.values()), default=0)


def pick_save(points: list[CurvePoint]) -> CurvePoint:
    """The save whose worst condition does best, since the goal is a success rate on every condition;
    among those, the most successes over all conditions; then the later save, trained longer and at a
    lower learning rate."""
    if not points:
        raise ValueError("no saved checkpoint to pick from")
    return max(points, key=lambda p: (worst_condition_successes(p), p.successes, p.step))


def curve_chart(robot: str, points: list[CurvePoint], what: str = "closed-loop success"):
    """RGB image: success rate over all conditions against training steps, one line per policy."""
    from lerobot_hdpl.experiments.plots import GREY, PALETTE, line_plot

    policies = list(dict.fromkeys(p.policy for p in points))
    series = []
    for colour, policy in zip(PALETTE, policies):
        mine = [p for p in points if p.policy == policy]
        series.append((np.array([p.step for p in mine], float), np.array([p.successes / p.trials for p in mine]),
                       policy, colour, False))
    steps = np.array([p.step for p in points], float)
    goal_x = np.linspace(steps.min(), steps.max(), 41)  # enough segments to be drawn dashed
    series.append((goal_x, np.full(goal_x.shape, GOAL_SUCCESS), f"goal {GOAL_SUCCESS:.0%}", GREY, True))
    return line_plot(series, f"{robot}: {what}, all conditions", xlabel="training step",
                     y_range=(0.0, 1.0))


def write_learning_curve(robot: str, points: list[CurvePoint], out_dir: Path, stem: str = "learning_curve",
                         picked: dict[str, int] | None = None, what: str = "closed-loop success") -> tuple[Path, Path]:
    """Write `<stem>_<robot>.json` and `.png` under out_dir; `picked`, the step of the save picked per
    policy, goes into the JSON."""
    from lerobot_hdpl.experiments.plots import save_png

    out_dir.mkdir(parents=True, exist_ok=True)
    json_path, png_path = out_dir / f"{stem}_{robot}.json", out_dir / f"{stem}_{robot}.png"
    record = {"robot": robot, "points": [p.__dict__ for p in points]} | ({"picked": picked} if picked else {})
    json_path.write_text(json.dumps(record, indent=2))
    save_png(png_path, curve_chart(robot, points, what))
    return json_path, png_path

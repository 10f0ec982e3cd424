"""All policies of a reproduction side by side: size, training time, latency, success per condition.

The paper compares only its two LSTM models; this table adds LeRobot's ACT and Diffusion Policy
(`experiments/baselines.py`) trained on the same dataset. Success counts are the ones
`lerobot-eval` produced for the robot's table; the training time is the wall clock of its
`lerobot-train` run on this machine; the latency is measured here, in closed loop in the sim.
"""

from __future__ import annotations

import json
import statistics
from dataclasses import asdict, dataclass
from pathlib import Path

import torch

from lerobot_hdpl.experiments.pipeline import checkpoint_id, made_from
from lerobot_hdpl.experiments.tables import OUTCOMES, ConditionResult

LATENCY_THREADS = 1
"""Torch threads while timing `select_action`: one core, as a robot's control loop would give it."""


@dataclass
class PolicyProfile:
    """What a checkpoint costs: its size and its per-step inference time in closed loop."""

    policy: str
    parameters: int
    """Parameters of the policy (trainable or not)."""
    latency_p50_ms: float
    """Median time of one control step: pre-processor, `select_action`, post-processor."""
    latency_p99_ms: float
    """99th percentile: for a chunking policy (ACT, Diffusion) the steps that compute a new chunk."""
    latency_mean_ms: float
    """Mean over the episode: the cost per step, chunk computation spread over the chunk."""
    steps_timed: int
    """Control steps in the timed episode."""


def profile_checkpoint(checkpoint: Path, policy_name: str, robot: str, task: str, seed: int) -> PolicyProfile:
    """Run one closed-loop episode of the checkpoint in the sim, timing each control step."""
    from lerobot_hdpl.experiments.closed_loop import load_policy, run_episode

    policy, preprocessor, postprocessor = load_policy(checkpoint)
    times_ms: list[float] = []
    threads = torch.get_num_threads()
    torch.set_num_threads(LATENCY_THREADS)
    try:
        run_episode(policy, preprocessor, postprocessor, robot, task, seed, warm_up=True,
                    on_step=lambda _obs, _batch, seconds, _env: times_ms.append(seconds * 1e3))
    finally:
        torch.set_num_threads(threads)
    summary = latency_summary(times_ms)
    return PolicyProfile(
        policy=policy_name,
        parameters=sum(p.numel() for p in policy.parameters()),
        latency_p50_ms=summary["p50_ms"],
        latency_p99_ms=summary["p99_ms"],
        latency_mean_ms=summary["mean_ms"],
        steps_timed=summary["n"],
    )


def latency_summary(times_ms: list[float]) -> dict:
    """p50 / p99 / mean (ms) and count of per-step times, as the comparison and the benchmarks report them."""
    ordered = sorted(times_ms)
    return {
        "p50_ms": statistics.median(ordered),
        "p99_ms": ordered[min(len(ordered) - 1, round(0.99 * (len(ordered) - 1)))],
        "mean_ms": statistics.fmean(ordered),
        "n": len(ordered),
    }


def cached_profile(checkpoint: Path, policy_name: str, robot: str, task: str, seed: int, path: Path) -> PolicyProfile:
    """`profile_checkpoint`, kept in `path` so a resumed reproduction does not time it again."""
    if path.exists():
        cached = json.loads(path.read_text())
        if made_from(path, cached.get("checkpoint_id"), checkpoint):
            return PolicyProfile(**cached["profile"])
    profile = profile_checkpoint(checkpoint, policy_name, robot, task, seed)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"checkpoint": str(checkpoint), "checkpoint_id": checkpoint_id(checkpoint),
                                "task": task, "seed": seed,
                                "threads": LATENCY_THREADS, "profile": asdict(profile)}, indent=2))
    return profile


def comparison_rows(results: list[ConditionResult], profiles: dict[str, PolicyProfile],
                    train_s: dict[str, float | None], train_from_step: dict[str, int] | None = None) -> list[dict]:
    """One row per policy (in the order of `profiles`): its profile, training time and per-condition outcomes.

    `train_from_step`: for a run resumed after an interruption, the save its training time counts from."""
    rows = []
    for name, profile in profiles.items():
        mine = [r for r in results if r.policy == name]
        rows.append(asdict(profile) | {
            "train_s": train_s.get(name),
            "train_from_step": (train_from_step or {}).get(name),
            "conditions": {r.task: r.counts() | {"trials": r.trials, "both_reached": sum(r.both_reached),
                                                 "lifted": sum(r.lifted)} for r in mine},
            "success_total": sum(r.counts()["success"] for r in mine),
            "trials_total": sum(r.trials for r in mine),
        })
    return rows


def comparison_markdown(robot: str, rows: list[dict], tasks: tuple[str, ...]) -> str:
    """Markdown: parameters, training time, latency, then success (and the robot's failure classes) per
    condition, with how many trials lifted the box with both hands (a "fail" that lifted it put it
    down off target; one that did not never got a grasp)."""
    names = OUTCOMES[robot]
    header = ["policy", "parameters", "training time", "latency p50 / p99 / mean (ms)",
              *[f"{task} ({' / '.join(names)})" for task in tasks], "success, all conditions"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in rows:
        train = "n/a" if row["train_s"] is None else f"{row['train_s'] / 60:.0f} min"
        if row["train_s"] is not None and row.get("train_from_step"):
            train += f" (from step {row['train_from_step']})"
        cells = [row["policy"], f"{row['parameters'] / 1e6:.2f}M", train,
                 f"{row['latency_p50_ms']:.2f} / {row['latency_p99_ms']:.2f} / {row['latency_mean_ms']:.2f}"]
        for task in tasks:
            counts = row["conditions"].get(task)
            cells.append(" / ".join(str(counts[n]) for n in names) + f" of {counts['trials']}, {counts['lifted']} lifted"
                         if counts else "n/a")
        cells.append(f"{row['success_total']}/{row['trials_total']}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_chart(robot: str, rows: list[dict], tasks: tuple[str, ...]):
    """RGB image: per condition one bar per policy, split into its outcome classes."""
    from lerobot_hdpl.experiments.plots import OUTCOME_COLOURS, stacked_bars

    names = OUTCOMES[robot]
    fractions = [[[row["conditions"][task][n] / row["conditions"][task]["trials"] for n in names]
                  if task in row["conditions"] else [0.0] * len(names) for row in rows] for task in tasks]
    bars = [(row["policy"][0].upper(), row["policy"]) for row in rows]
    return stacked_bars(list(tasks), bars, fractions, [(n, OUTCOME_COLOURS[n]) for n in names],
                        f"{robot}: outcomes per condition and policy")


def write_comparison(robot: str, rows: list[dict], tasks: tuple[str, ...], out_dir: Path) -> tuple[Path, Path, Path]:
    """Write `comparison_<robot>.md`, `.json` and `.png` (outcomes per condition) under out_dir."""
    from lerobot_hdpl.experiments.plots import save_png

    md_path, json_path = out_dir / f"comparison_{robot}.md", out_dir / f"comparison_{robot}.json"
    png_path = out_dir / f"comparison_{robot}.png"
    md_path.write_text(comparison_markdown(robot, rows, tasks))
    json_path.write_text(json.dumps({"robot": robot, "latency_threads": LATENCY_THREADS, "rows": rows}, indent=2))
    save_png(png_path, comparison_chart(robot, rows, tasks))
    return md_path, json_path, png_path

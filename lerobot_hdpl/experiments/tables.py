"""Outcome tables: the paper's numbers, ours beside them, Wilson intervals, Markdown and JSON."""

from __future__ import annotations

import json
import math
from collections import Counter
from dataclasses import dataclass, field
from pathlib import Path

from lerobot_hdpl.envs.description import TABLE_POSITIONS

# Outcome classes per robot, in the paper's column order.
OUTCOMES = {
    "tomm": ("success", "force_error", "fail"),
    "airec": ("success", "fall", "fail"),
}

# Test conditions per robot (env task names), in the paper's row order.
TEST_TASKS = {
    "tomm": ("box_22cm",),
    "airec": ("untrained", "cardboard", "blue", "white"),
}
# The condition no demonstration showed: the headline of each robot's table and figures.
UNTAUGHT_TASK = {"tomm": "box_22cm", "airec": "untrained"}

# Table I (TOMM, untaught 22 cm box) and Table II (AIREC): counts out of 10 trials.
PAPER_RESULTS: dict[str, dict[str, dict[str, tuple[int, ...]]]] = {
    "tomm": {
        "hierarchical_sarnn": {"box_22cm": (5, 3, 2)},
        "single_sarnn": {"box_22cm": (0, 2, 8)},
    },
    "airec": {
        "hierarchical_sarnn": {"untrained": (8, 0, 2), "cardboard": (4, 4, 2), "blue": (7, 0, 3), "white": (10, 0, 0)},
        "single_sarnn": {"untrained": (7, 0, 3), "cardboard": (0, 0, 10), "blue": (0, 0, 10), "white": (0, 0, 10)},
    },
}
PAPER_TRIALS = 10
# The paper also reports how often both hands reached the box on TOMM (Table I text).
PAPER_TOMM_REACHED = {"hierarchical_sarnn": 8, "single_sarnn": 2}


def wilson_interval(successes: int, trials: int, z: float = 1.959964) -> tuple[float, float]:
    """Wilson score interval for a binomial proportion (95% by default)."""
    if trials <= 0:
        return (float("nan"), float("nan"))
    p = successes / trials
    denom = 1 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * math.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return (max(0.0, centre - half), min(1.0, centre + half))


@dataclass
class ConditionResult:
    """Outcomes of the trials of one policy on one test condition."""

    robot: str
    policy: str
    task: str
    outcomes: list[str] = field(default_factory=list)
    both_reached: list[bool] = field(default_factory=list)
    lifted: list[bool] = field(default_factory=list)
    """Per trial: both hands held the box `envs.task.LIFT_MIN_M` off the table (whatever happened next)."""
    positions: list[int] = field(default_factory=list)
    """Per trial: the box's table position (`TABLE_POSITIONS` index); empty where the log has none."""

    @property
    def trials(self) -> int:
        return len(self.outcomes)

    def counts(self) -> dict[str, int]:
        counter = Counter(self.outcomes)
        unknown = set(counter) - set(OUTCOMES[self.robot])
        if unknown:
            raise ValueError(f"{self.robot}: unknown outcome(s) {sorted(unknown)}; expected {OUTCOMES[self.robot]}")
        return {name: counter.get(name, 0) for name in OUTCOMES[self.robot]}

    def success_by_position(self) -> dict[str, list[int]] | None:
        """`TABLE_POSITIONS` name -> [successes, trials] at that position; None without positions.
        Failures in these sims tend to gather at one position, which the totals hide."""
        if not self.positions:
            return None
        if len(self.positions) != self.trials:
            raise ValueError(f"{self.policy} on {self.task}: {len(self.positions)} positions for {self.trials} trials")
        by_position = {name: [0, 0] for name in TABLE_POSITIONS}
        for index, outcome in zip(self.positions, self.outcomes, strict=True):
            if not 0 <= index < len(TABLE_POSITIONS):
                raise ValueError(f"{self.policy} on {self.task}: unknown table position index {index}")
            by_position[TABLE_POSITIONS[index]][0] += outcome == "success"
            by_position[TABLE_POSITIONS[index]][1] += 1
        return by_position

    def to_json(self) -> dict:
        counts = self.counts()
        low, high = wilson_interval(counts["success"], self.trials)
        paper = PAPER_RESULTS.get(self.robot, {}).get(self.policy, {}).get(self.task)
        return {
            "robot": self.robot,
            "policy": self.policy,
            "task": self.task,
            "trials": self.trials,
            "counts": counts,
            "success_rate": counts["success"] / self.trials if self.trials else float("nan"),
            "success_wilson95": [low, high],
            "both_reached": sum(self.both_reached),
            "lifted": sum(self.lifted),
            "success_by_position": self.success_by_position(),
            "paper_counts": dict(zip(OUTCOMES[self.robot], paper, strict=True)) if paper else None,
            "paper_trials": PAPER_TRIALS if paper else None,
        }


def markdown_table(results: list[ConditionResult]) -> str:
    """One row per (policy, condition): ours as n/N per outcome, the paper's beside it."""
    if not results:
        return ""
    robot = results[0].robot
    names = OUTCOMES[robot]
    # "lifted" shows what "fail" hides: a box lifted and held with both hands, then put down too far
    # from its start (beyond `envs.task.PUT_BACK_TOLERANCE_M`) counts as a fail, as does a box never grasped.
    header = ["policy", "condition", *names, "both reached", "lifted", "success 95% CI",
              "success by position (" + " / ".join(TABLE_POSITIONS) + ")", "paper (" + " / ".join(names) + ")"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for result in results:
        row = result.to_json()
        counts = row["counts"]
        low, high = row["success_wilson95"]
        paper = row["paper_counts"]
        paper_cell = " / ".join(f"{paper[n]}/{PAPER_TRIALS}" for n in names) if paper else "n/a"
        by_position = row["success_by_position"]
        position_cell = " / ".join(f"{s}/{n}" for s, n in by_position.values()) if by_position else "n/a"
        cells = [
            result.policy,
            result.task,
            *[f"{counts[n]}/{result.trials}" for n in names],
            f"{row['both_reached']}/{result.trials}",
            f"{row['lifted']}/{result.trials}",
            f"{low:.2f}-{high:.2f}",
            position_cell,
            paper_cell,
        ]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def write_tables(results: list[ConditionResult], out_dir: Path, name: str, note: str = "") -> tuple[Path, Path]:
    """Write `<name>.md` (with `note` under the table) and `<name>.json` under out_dir; returns both paths."""
    out_dir.mkdir(parents=True, exist_ok=True)
    md_path, json_path = out_dir / f"{name}.md", out_dir / f"{name}.json"
    md_path.write_text(markdown_table(results) + (f"\n{note}\n" if note else ""))
    json_path.write_text(json.dumps([r.to_json() for r in results], indent=2))
    return md_path, json_path

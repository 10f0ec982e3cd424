"""How a two-hand grasp went: a weak squeeze, or a lift out of step?

Two kinds of AIREC fall have been told apart this way (docs/investigations.md, "Why the AIREC grasps
fall"): hands that squeeze as hard as the demonstrator's but lift one after the other, and hands that
lift together with half its squeeze. `GraspTrace` keeps, at every control step of an episode (policy
or demonstrator), the privileged sim state that separates them; `GraspTrace.summary` reduces it to
one row per episode and `by_outcome` to medians per outcome:

- `lift_lag_steps`: the right hand's lift step minus the left's (`lift_steps`: each hand rising
  from the lowest point it came down to); the demonstrator's is 0;
- `squeeze_n`: each hand's touch force over the `BEFORE_UP_STEPS` steps before the box leaves the
  table, and `palm_above_box_centre_cm`: how high on the box's faces the hands hold it then;
- `command_jitter`: RMS second difference of the commands while both hands hold the box (the
  action's units), the step-to-step shake the policy adds;
- `max_tilt_deg`, `max_hand_gap_cm`: how far the box tilted, and the hands' height difference,
  while held;
- `closest_face_gap_cm`: how close each hand came to the box face on its side before the box left
  the table (negative: pressed past it), which tells hands that never closed to a box's width (the
  1000-step TOMM policies on the untaught 22 cm box) from hands that touched it;
- `touch_steps`: the first step each hand is at its box face (within `TOUCH_GAP_M`, or feeling more
  than `TOUCH_FORCE_N`) before the box leaves the table, and `touch_lag_steps`: the right's minus
  the left's, which tell a hand that stopped short (None) from one that got there late (the TOMM
  policies right of centre);
- `lift_opening_cm`: how far the commands move the hands out from the box faces (the mean of both
  hands' commanded face gaps, `BoxLiftEnv.commanded_face_gaps_m`; positive: told to open) over the
  `LIFT_OPENING_STEPS` steps after the box leaves the table, which tells hands that let go because
  they were told to open (AIREC's falls) from hands that slipped while told to squeeze.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from lerobot_hdpl.envs.task import LIFT_MIN_M

LIFT_RISE_M = LIFT_MIN_M
"""A hand has lifted once it is this far above the lowest point it came down to (the task's lift height)."""
LIFT_DESCENT_M = 0.05
"""... and that lowest point is at least this far below where the hand started (it went down to the box)."""
BOX_UP_M = 0.005
"""The box has left the table once its bottom face is this far above the table top."""
BEFORE_UP_STEPS = 3
"""The squeeze is measured over this many control steps before the box leaves the table."""
TOUCH_GAP_M = 0.001
"""A hand touches its face once its hand point is this close outside it: where the TOMM palm's
proximity first reads zero, the gap is 0.5-0.6 mm (the guarded-close demonstrator)."""
TOUCH_FORCE_N = 0.3
"""... or once it feels more than this: AIREC's hand point is its palm, which stays 4-5 mm outside
its face while the fingertip pads press it, so there only the taxels tell the touch (0.5-2.9 N at the
guarded close's 2 mm)."""
LIFT_OPENING_STEPS = 10
"""The commanded squeeze is compared over this many control steps (1 s) after the box leaves the table:
the demonstrators' lifts take 1-1.5 s."""


def _first_steps(happened: np.ndarray) -> list[int | None]:
    """For each hand (a column of `happened`, one row per step), the first step it is True; None: never."""
    return [int(np.argmax(column)) if column.any() else None for column in happened.T]


def _right_minus_left(steps: list[int | None]) -> int | None:
    """How many steps after the left hand the right one did it (None unless both did)."""
    left, right = steps
    return None if left is None or right is None else right - left


def lift_steps(heights: np.ndarray) -> list[int | None]:
    """For each hand (columns 0 and 1 of `heights`, metres), the first step it is `LIFT_RISE_M` above
    the lowest point it has come down to, once that is `LIFT_DESCENT_M` below its start; None: never."""
    hands = heights[:, :2]
    lowest = np.minimum.accumulate(hands, axis=0)
    return _first_steps((hands > lowest + LIFT_RISE_M) & (lowest < hands[0] - LIFT_DESCENT_M))


def touch_steps(face_gaps: np.ndarray, hand_forces: np.ndarray | None = None) -> list[int | None]:
    """For each hand (columns of `face_gaps`, metres outside its face, and of `hand_forces`, newtons),
    the first step it is within `TOUCH_GAP_M` of its face or feels more than `TOUCH_FORCE_N`; None: never."""
    touching = face_gaps <= TOUCH_GAP_M
    if hand_forces is not None:
        touching = touching | (hand_forces > TOUCH_FORCE_N)
    return _first_steps(touching)


@dataclass
class GraspTrace:
    """One episode's per-step grasp state; `keep(env)` is called once per control step, before its command."""

    heights: list[np.ndarray] = field(default_factory=list)
    """Left hand, right hand and box bottom above the table (m)."""
    hand_forces: list[np.ndarray] = field(default_factory=list)
    """Each hand's touch force (N), as the low level's force limit reads it."""
    box_half_height_m: float = 0.0
    """Half the box's height: hand heights minus this and the box bottom's are heights above its centre."""
    box_start_y_m: float = 0.0
    """Where the box stood sideways at reset (m, + to the robot's left): which table position it was."""
    commands: list[np.ndarray] = field(default_factory=list)
    """The command the low level reached in the step before (the action's units)."""
    tilt_deg: list[float] = field(default_factory=list)
    both_grasped: list[bool] = field(default_factory=list)
    face_gaps: list[np.ndarray] = field(default_factory=list)
    """Each hand's distance outside its box face (m, `BoxLiftEnv.face_gaps_m`)."""
    commanded_face_gaps: list[np.ndarray] = field(default_factory=list)
    """... and where the step before's command put it (m, `BoxLiftEnv.commanded_face_gaps_m`)."""

    def keep(self, env) -> None:
        """Record the unwrapped `BoxLiftEnv` as it is now."""
        self.heights.append(env.heights)
        self.hand_forces.append(np.asarray(env.robot.hand_forces(env.data), dtype=np.float64))
        self.box_half_height_m = env.condition.height_m / 2.0
        self.box_start_y_m = float(env.box_start_pos[1])
        self.commands.append(env.last_command)
        self.tilt_deg.append(env.box_tilt_deg)
        self.both_grasped.append(env.both_grasped)
        self.face_gaps.append(env.face_gaps_m)
        self.commanded_face_gaps.append(env.commanded_face_gaps_m)

    def summary(self, outcome: str) -> dict:
        """The episode in one row (None where the event it needs never happened)."""
        heights, forces = np.stack(self.heights), np.stack(self.hand_forces)
        lifts = lift_steps(heights)
        up = np.flatnonzero(heights[:, 2] > BOX_UP_M)
        grasped = np.flatnonzero(self.both_grasped)
        row = {"outcome": outcome, "lift_steps": lifts, "lift_lag_steps": _right_minus_left(lifts),
               "box_up_step": int(up[0]) if len(up) else None,
               "squeeze_n": None, "palm_above_box_centre_cm": None, "command_jitter": None,
               "max_tilt_deg": None, "max_hand_gap_cm": None, "lift_opening_cm": None}
        # Up to the lift only: once the box is up (or has fallen over) its faces are no longer where
        # the hands had to close to.
        approach = np.stack(self.face_gaps)[: up[0] if len(up) and up[0] > 0 else len(self.face_gaps)]
        row["closest_face_gap_cm"] = (100 * approach.min(axis=0)).round(1).tolist()
        row["touch_steps"] = touch_steps(approach, forces[: len(approach)])
        row["touch_lag_steps"] = _right_minus_left(row["touch_steps"])
        if len(up) and up[0] > 0:
            before = slice(max(0, up[0] - BEFORE_UP_STEPS), up[0])
            centre = heights[before, 2:3] + self.box_half_height_m
            row["squeeze_n"] = forces[before].mean(axis=0).round(1).tolist()
            row["palm_above_box_centre_cm"] = (100 * (heights[before, :2] - centre).mean(axis=0)).round(1).tolist()
            commanded = np.stack(self.commanded_face_gaps).mean(axis=1)
            later = min(up[0] + LIFT_OPENING_STEPS, len(commanded) - 1)
            row["lift_opening_cm"] = round(100 * float(commanded[later] - commanded[up[0]]), 1)
        if len(grasped) >= 3:
            commands = np.stack(self.commands)[grasped]
            row["command_jitter"] = round(float(np.sqrt(np.mean(np.diff(commands, n=2, axis=0) ** 2))), 4)
            row["max_tilt_deg"] = round(float(np.max(np.asarray(self.tilt_deg)[grasped])), 1)
            row["max_hand_gap_cm"] = round(100 * float(np.max(np.abs(heights[grasped, 0] - heights[grasped, 1]))), 1)
        return row


def by_outcome(rows: list[dict]) -> dict[str, dict]:
    """Per outcome: how many episodes, and the median of each number over those that have it."""
    summary: dict[str, dict] = {}
    for outcome in sorted({r["outcome"] for r in rows}):
        group = [r for r in rows if r["outcome"] == outcome]
        entry: dict = {"episodes": len(group),
                       "one_hand_never_lifted": sum((r["lift_steps"][0] is None) != (r["lift_steps"][1] is None) for r in group),
                       "hands_never_touched": [sum(r["touch_steps"][hand] is None for r in group) for hand in (0, 1)]}
        for key in ("lift_lag_steps", "squeeze_n", "palm_above_box_centre_cm", "command_jitter", "max_tilt_deg",
                    "max_hand_gap_cm", "closest_face_gap_cm", "touch_lag_steps", "lift_opening_cm"):
            values = [r[key] for r in group if r[key] is not None]
            entry[key] = np.round(np.median(np.asarray(values, dtype=np.float64), axis=0), 4).tolist() if values else None
        summary[outcome] = entry
    return summary


def markdown(policy_rows: list[dict], demonstrator_rows: list[dict]) -> str:
    """The policy's medians by outcome, with the demonstrator's on the same seeds below."""
    header = ("| who | outcome | episodes | right lifts after left (steps) | one hand never lifts | squeeze before "
              "the box is up, L / R (N) | palms above box centre (cm) | command jitter | max tilt (deg) | max hand height gap (cm) | "
              "closest to its box face before the lift, L / R (cm) | right touches its face after left (steps) | "
              "episodes a hand never touches, L / R | commanded opening over the lift's first second (cm) |")
    lines = [header, "|" + "---|" * 14]

    def cell(value):
        if value is None:
            return "-"
        return " / ".join(f"{v:g}" for v in value) if isinstance(value, list) else f"{value:g}"

    for who, rows in (("policy", policy_rows), ("demonstrator", demonstrator_rows)):
        for outcome, e in by_outcome(rows).items():
            lines.append(f"| {who} | {outcome} | {e['episodes']} | {cell(e['lift_lag_steps'])} | {e['one_hand_never_lifted']} | "
                         f"{cell(e['squeeze_n'])} | {cell(e['palm_above_box_centre_cm'])} | {cell(e['command_jitter'])} | "
                         f"{cell(e['max_tilt_deg'])} | {cell(e['max_hand_gap_cm'])} | {cell(e['closest_face_gap_cm'])} | "
                         f"{cell(e['touch_lag_steps'])} | {cell(e['hands_never_touched'])} | {cell(e['lift_opening_cm'])} |")
    return "\n".join(lines) + "\n"


def demonstrator_grasp(robot: str, task: str, seed: int, demonstrator: dict | None = None) -> tuple[GraspTrace, str]:
    """The scripted demonstrator's episode of `seed` on `task`, traced as a policy's is; and its outcome.
    `demonstrator`: the env's demonstrator arguments (`training_data.demonstrator_settings`; None: plain)."""
    from lerobot_hdpl.envs.registry import ENVS
    from lerobot_hdpl.envs.rollout import run_expert_episode

    env, trace = ENVS[robot](task=task, **(demonstrator or {})), GraspTrace()
    try:
        episode = run_expert_episode(env, seed, on_step=trace.keep)
    finally:
        env.close()
    return trace, episode.outcome

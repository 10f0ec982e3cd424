"""`lerobot-hdpl figures`: the paper's Figs. 5-8 as PNGs, from any checkpoint, in closed loop.

    lerobot-hdpl figures --policy CKPT [--baseline CKPT] --robot tomm|airec --out DIR

The policy runs in the sim exactly as in `lerobot-eval` (LeRobot's observation conversion and
the checkpoint's own pre/post processors) with `record_trace` on, so every step's internal
states, attention points and predictions are kept:

- fig5_attention.png: the encoded (o) and predicted (+) attention points of each side drawn over
  that side's image along an untaught-condition episode;
- fig6_force.png: predicted against measured force (and proximity on TOMM) of each hand;
- fig7_pca_states.png: PCA of the Left-, Right- and Union-LSTM cell states, one colour per condition
  (taught ones against the untaught one);
- fig8_hier_vs_single.png (with --baseline): PCA of the internal states of both models on the
  untaught test condition;
- lift_heights.png: both hands' and the box's heights over an untaught-condition episode (and
  over the first episode that dropped the box, if one did), each beside the scripted
  demonstrator's episode of the same seed, with the step at which each hand lifts: whether the two
  arms lift together. Not a figure of the paper; it shows why AIREC grasps fall.
- face_gaps.png: each hand's distance outside its box face over every untaught-condition episode
  (one row per episode: with the default 3 episodes, one per table position), beside the
  demonstrator's on the same seed, with the palms' proximity range on TOMM, and dashed where each
  hand's command put it: does the reach end where the box stands, near enough for the palms to
  sense it, and do the commands keep pressing past the faces as the box is lifted? Not a figure of
  the paper; it shows a reach that is the same wherever the box stands, and AIREC hands told to
  open as they lift.
- sideways_drift.png: the box's sideways offset from where it stood over every episode above,
  coloured by outcome, against the put-back tolerance; and a push test on the first episode that
  lifted the box (untaught condition first): the held box pushed sideways for 0.4 s
  (experiments/disturbance.py), by the policy and by the demonstrator on the same seed: does the
  controller bring it back? Not a figure of the paper; it shows where lifted boxes go astray.
- grasps.md (and grasps.json): how each episode's two-hand grasp went (experiments/grasp_stats.py):
  when each hand lifts, how hard they squeeze and how high on the box's faces just before the box
  leaves the table, how much the commands shake while it is held, how close each hand came to its
  box face and when it touched it; medians by outcome, beside the demonstrator's on the same seeds.
  Not a figure of the paper; it tells a weak squeeze from a lift out of step, and hands that touched
  (early or late) from hands that stopped short.
- points_vs_box.png (and points_vs_box.json): the first step's attention points of many resets
  over every condition (experiments/point_probe.py), drawn over each side's image and coloured by
  where the box stood, with how well they predict that: before touch the points are all the
  policy knows of the box. Not a figure of the paper; it shows whether the reach can aim.
- reach_vs_box.png (and reach_vs_box.json): the same resets run on in closed loop for the first
  `REACH_STEPS` steps, the policy's and the demonstrator's: how far each hand moves sideways per
  centimetre the box stands aside, how the hands' gap follows the box's width, and how well each
  LSTM's hidden state tells where the box stands. Not a figure of the paper; it tells a blind reach
  from one that knows where the box is and does not act on it.

Unlike `reproduce`, this module runs the policy in-process (`experiments/closed_loop.py`), because
it reads the policy's internal states, which no LeRobot command exposes.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from lerobot_hdpl.control import POLICY_PERIOD_S
from lerobot_hdpl.envs.task import PUT_BACK_TOLERANCE_M
from lerobot_hdpl.envs.tomm import PROXIMITY_RANGE_M
from lerobot_hdpl.experiments.closed_loop import (add_filter_weight_arguments, filter_weight_overrides, load_policy,
                                                  run_episode)
from lerobot_hdpl.experiments.disturbance import PUSH_FORCE_N, SidePush
from lerobot_hdpl.experiments.grasp_stats import GraspTrace, by_outcome, demonstrator_grasp, lift_steps, markdown
from lerobot_hdpl.experiments.plots import OUTCOME_COLOURS, PALETTE, hstack, line_plot, pca_2d, save_png, text, trajectory_plot, vstack
from lerobot_hdpl.experiments.point_probe import SIDES, PointProbe, probe_box
from lerobot_hdpl.experiments.training_data import demonstrator_settings
from lerobot_hdpl.experiments.tables import UNTAUGHT_TASK

COMPARISON_FIGURE = "fig8_hier_vs_single.png"
"""The one figure that needs --baseline (a single_sarnn checkpoint)."""
FIGURE_FILES = ("fig5_attention.png", "fig6_force.png", "fig7_pca_states.png", COMPARISON_FIGURE,
                "lift_heights.png", "face_gaps.png", "sideways_drift.png", "points_vs_box.png", "reach_vs_box.png")
"""The PNGs `run` writes into --out (COMPARISON_FIGURE only with --baseline)."""
FIGURE_RECORDS = ("points_vs_box.json", "reach_vs_box.json", "grasps.json", "grasps.md")
"""... and the numbers it writes beside them."""

# Conditions shown per robot: the taught ones first, then the untaught test (paper Fig. 7).
FIGURE_TASKS = {"tomm": ("box_26cm", "box_32cm", "box_22cm"), "airec": ("fabric", "cardboard", "blue", "white", "untrained")}


@dataclass
class Rollout:
    """One closed-loop episode of a policy with everything the figures need."""

    task: str
    seed: int
    outcome: str
    left_images: np.ndarray  # (T, H, W, 3) uint8
    right_images: np.ndarray
    state_names: list[str]
    measured_state: np.ndarray  # (T, S), the policy's [0, 1] units
    predicted_state: np.ndarray  # (T, S): predicted at step t for step t + 1
    trace: dict[str, np.ndarray]  # (T, ...) per key
    box_offsets: np.ndarray  # (T, 2): the box's horizontal offset from where it stood (m), privileged
    lifted: bool  # both hands held the box LIFT_MIN_M up at some step
    grasp: GraspTrace  # hands' and box's heights, hand forces and commands per step, privileged

    @cached_property
    def heights(self) -> np.ndarray:
        """(T, 3): left hand, right hand, box bottom above the table (m), from the grasp trace."""
        return np.stack(self.grasp.heights)


def rollout(policy, preprocessor, postprocessor, robot: str, task: str, seed: int) -> Rollout:
    """One closed-loop episode of a SARNN policy, keeping its internal states at every step."""
    from lerobot.utils.constants import OBS_STATE

    from lerobot_hdpl.policies.sarnn.core import to_unit_range

    lefts, rights, measured, offsets = [], [], [], []
    grasp = GraspTrace()

    def keep(obs: dict, batch: dict, _seconds: float, env) -> None:
        lefts.append(obs["pixels"]["left"])
        rights.append(obs["pixels"]["right"])
        measured.append(to_unit_range(batch[OBS_STATE][0]).numpy())  # the model's own [0, 1] units
        offsets.append(env.box_pos[:2] - env.box_start_pos[:2])
        grasp.keep(env)

    policy.record_trace = True  # cleared by the episode's reset, appended to by every select_action
    info, state_names = run_episode(policy, preprocessor, postprocessor, robot, task, seed, on_step=keep)
    trace = {k: v[:, 0].float().numpy() for k, v in policy.stacked_trace().items()}
    return Rollout(task, seed, info["outcome"], np.stack(lefts), np.stack(rights), state_names,
                   np.stack(measured), trace["state_pred"], trace, np.stack(offsets),
                   bool(info["lifted"]), grasp)


def fig5_attention(run: Rollout, every: int = 15, scale: int = 3) -> np.ndarray:
    """Attention points over each side's image: encoded (circle) and predicted for the next step (cross)."""
    import cv2

    rows = []
    for side, images in (("left", run.left_images), ("right", run.right_images)):
        tiles = []
        for t in range(0, len(images), every):
            tile = cv2.resize(images[t], None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)[:, :, ::-1].copy()
            size = tile.shape[0]
            for k, (x, y) in enumerate(run.trace[f"{side}_points"][t]):
                cv2.circle(tile, (int(x * size), int(y * size)), 5, PALETTE[k % len(PALETTE)][::-1], 2)
            for k, (x, y) in enumerate(run.trace[f"{side}_points_pred"][t]):
                cv2.drawMarker(tile, (int(x * size), int(y * size)), PALETTE[k % len(PALETTE)][::-1], cv2.MARKER_CROSS, 9, 1)
            tile = tile[:, :, ::-1].copy()
            text(tile, f"t={t}", (3, 12), 0.4, (255, 255, 255))
            tiles.append(tile)
        row = hstack(tiles, gap=2)
        label = np.full((22, row.shape[1], 3), 255, np.uint8)
        text(label, f"{side} image ({run.task}, seed {run.seed}, outcome {run.outcome}): o encoded, + predicted", (4, 15))
        rows.append(vstack([label, row], gap=0))
    return vstack(rows)


def fig6_force(run: Rollout) -> np.ndarray:
    """Predicted (solid) against measured (dashed) touch signals of each hand, normalized [0, 1]."""
    t = np.arange(len(run.measured_state))
    wanted = [n for n in run.state_names if n.endswith(("force", "proximity", "force_1"))]
    panels = []
    for side in ("left", "right"):
        series = []
        for i, name in enumerate(n for n in wanted if n.startswith(side)):
            j = run.state_names.index(name)
            color = PALETTE[i % len(PALETTE)]
            # state_pred at step t is the prediction for t + 1: shift it onto the step it predicts.
            series.append((t[1:], run.predicted_state[:-1, j], f"{name} pred", color, False))
            series.append((t, run.measured_state[:, j], f"{name} meas", color, True))
        panels.append(line_plot(series, f"{side} hand ({run.task}, {run.outcome})", ylabel="normalized"))
    return hstack(panels)


def _pca_trajectories(runs: list[Rollout], key: str, group_of) -> dict[str, list[np.ndarray]]:
    """Each run's `key` state projected on the first two principal components of all runs' states,
    grouped by `group_of(run)` (in first-seen order)."""
    mean, components = pca_2d(np.concatenate([r.trace[key] for r in runs]))
    groups: dict[str, list[np.ndarray]] = {}
    for r in runs:
        groups.setdefault(group_of(r), []).append((r.trace[key] - mean) @ components.T)
    return groups


def _pca_panel(runs: list[Rollout], key: str, title: str, color_of: dict[str, tuple]) -> np.ndarray:
    groups = _pca_trajectories(runs, key, lambda r: r.task)
    return trajectory_plot([(trajs, task, color_of[task]) for task, trajs in groups.items()], title)


def fig7_pca(runs: list[Rollout]) -> np.ndarray:
    """PCA of each LSTM's cell state, one colour per condition (paper Fig. 7)."""
    color_of = {task: PALETTE[i % len(PALETTE)] for i, task in enumerate(dict.fromkeys(r.task for r in runs))}
    keys = [("left_c", "Left-LSTM c"), ("right_c", "Right-LSTM c"), ("union_c", "Union-LSTM c")]
    keys = [(k, t) for k, t in keys if k in runs[0].trace] or [("c", "LSTM c")]
    return hstack([_pca_panel(runs, key, title, color_of) for key, title in keys])


def fig8_compare(hier: list[Rollout], single: list[Rollout]) -> np.ndarray:
    """PCA of the internal states on the untaught test: hierarchical (union c) against single (c), one
    colour per outcome (the comparison chart's)."""
    def panel(runs, key, name):
        by_outcome = sorted(_pca_trajectories(runs, key, lambda r: r.outcome).items())
        groups = [(trajs, f"{outcome} ({len(trajs)})", OUTCOME_COLOURS[outcome]) for outcome, trajs in by_outcome]
        return trajectory_plot(groups, f"{name}: {key}")
    return hstack([panel(hier, "union_c", "hierarchical"), panel(single, "c", "single")])


def _lift_panel(heights: np.ndarray, title: str) -> np.ndarray:
    t = np.arange(len(heights))
    left, right = lift_steps(heights)
    lifted = [f"{side} at {step}" if step is not None else f"{side} never" for side, step in (("left", left), ("right", right))]
    series = [(t, 100 * heights[:, 0], "left hand", PALETTE[0], False),
              (t, 100 * heights[:, 1], "right hand", PALETTE[1], False),
              (t, 100 * heights[:, 2], "box bottom", PALETTE[2], False)]
    return line_plot(series, title, size=(300, 620), xlabel=f"step (lifts: {', '.join(lifted)})",
                     ylabel="cm above table")


def fig_lift_heights(runs: list[Rollout], demonstrations: dict, untaught: str) -> np.ndarray:
    """Hands' and box's heights of the policy (left column) against the demonstrator on the same
    seed (right column, from `demonstrations`: (task, seed) -> (GraspTrace, outcome)): an
    untaught-condition episode, and the first one that dropped the box."""
    shown = [next(r for r in runs if r.task == untaught)]
    shown += [r for r in runs if r.outcome == "fall" and r is not shown[0]][:1]
    rows = []
    for run in shown:
        demonstration, outcome = demonstrations[run.task, run.seed]
        rows.append(hstack([
            _lift_panel(run.heights, f"policy, {run.task} seed {run.seed}: {run.outcome}"),
            _lift_panel(np.stack(demonstration.heights), f"demonstrator, same seed: {outcome}"),
        ]))
    return vstack(rows)


FACE_GAP_AXIS_CM = (-5.0, 25.0)
"""The face-gap panels show 5 cm pressed in to 25 cm out (TOMM's hands start about 19 cm out;
gaps beyond are drawn at the edge)."""
SENSING_RANGE_M = {"tomm": PROXIMITY_RANGE_M}
"""How far a palm senses a face before touching it, per robot (AIREC's hands have touch only)."""


def face_gap_panel(trace: GraspTrace, title: str, sensing_m: float | None) -> np.ndarray:
    """Each hand's distance outside its box face over one episode (solid), and where its command put it
    (dashed: a hand told to open as it lifts lets go; `lerobot-hdpl hold` draws it too)."""
    gaps_cm = np.clip(100 * np.stack(trace.face_gaps), *FACE_GAP_AXIS_CM)
    commanded_cm = np.clip(100 * np.stack(trace.commanded_face_gaps), *FACE_GAP_AXIS_CM)
    t = np.arange(len(gaps_cm))
    series = [(t, np.zeros(len(t)), "box face", (0, 0, 0), True)]
    if sensing_m is not None:
        series.append((t, np.full(len(t), 100 * sensing_m), "proximity range", (120, 120, 120), True))
    series += [(t, gaps_cm[:, 0], "left hand", PALETTE[0], False), (t, gaps_cm[:, 1], "right hand", PALETTE[1], False),
               (t, commanded_cm[:, 0], "left commanded", PALETTE[0], True),
               (t, commanded_cm[:, 1], "right commanded", PALETTE[1], True)]
    return line_plot(series, title, size=(300, 620), ylabel="cm outside its face", y_range=FACE_GAP_AXIS_CM)


def fig_face_gaps(runs: list[Rollout], demonstrations: dict, untaught: str, robot: str) -> np.ndarray:
    """Each hand's gap to its box face, the policy (left column) against the demonstrator on the same
    seed (right column): one row per untaught-condition episode."""
    sensing_m, rows = SENSING_RANGE_M.get(robot), []
    for run in (r for r in runs if r.task == untaught):
        demonstration, outcome = demonstrations[run.task, run.seed]
        where = f"box y {100 * run.grasp.box_start_y_m:+.0f} cm"
        rows.append(hstack([
            face_gap_panel(run.grasp, f"policy, {run.task} seed {run.seed}, {where}: {run.outcome}", sensing_m),
            face_gap_panel(demonstration, f"demonstrator, same seed: {outcome}", sensing_m),
        ]))
    return vstack(rows)


DRIFT_AXIS_CM = 15.0
"""The sideways panels show +-15 cm (offsets beyond are drawn at the edge: a dropped box flies off)."""


def _sideways_cm(offsets_m) -> np.ndarray:
    return np.clip(100 * np.asarray(offsets_m, dtype=np.float64), -DRIFT_AXIS_CM, DRIFT_AXIS_CM)


def _drift_panel(runs: list[Rollout]) -> np.ndarray:
    tolerance = 100 * PUT_BACK_TOLERANCE_M
    steps = np.arange(max(len(r.box_offsets) for r in runs))
    series = [(steps, np.full(len(steps), sign * tolerance), "put-back tolerance" if sign > 0 else "", (0, 0, 0), True)
              for sign in (1, -1)]
    shown = set()
    for run in runs:
        label = "" if run.outcome in shown else run.outcome
        shown.add(run.outcome)
        series.append((np.arange(len(run.box_offsets)), _sideways_cm(run.box_offsets[:, 1]), label,
                       OUTCOME_COLOURS[run.outcome], False))
    ends = [100 * abs(r.box_offsets[-1, 1]) for r in runs if r.outcome == "fail"]
    note = f"{len(ends)} fails end {np.median(ends):.0f} cm off (median), max {max(ends):.0f}" if ends else "no fails"
    return line_plot(series, f"policy: box's sideways offset, {len(runs)} episodes", size=(300, 620),
                     xlabel=f"step; {note}", ylabel="cm", y_range=(-DRIFT_AXIS_CM, DRIFT_AXIS_CM))


def _push_panel(policy_push: SidePush, demo_push: SidePush, title: str) -> np.ndarray:
    series = [(np.arange(len(p.offsets_m)), _sideways_cm(p.offsets_m), f"{who}: {p.summary()}", colour, False)
              for p, who, colour in ((policy_push, "policy", PALETTE[0]), (demo_push, "demonstrator", PALETTE[3]))]
    span = np.array([-DRIFT_AXIS_CM, DRIFT_AXIS_CM])
    if policy_push.push_end is not None:  # the policy's push window: its two edges
        for edge in (policy_push.push_end - policy_push.steps, policy_push.push_end):
            series.append((np.array([edge, edge]), span, "policy's push" if edge == policy_push.push_end else "",
                           (0, 0, 0), True))
    return line_plot(series, title, size=(300, 620), ylabel="cm", y_range=(-DRIFT_AXIS_CM, DRIFT_AXIS_CM))


def fig_sideways_drift(runs: list[Rollout], policy_push: SidePush, demo_push: SidePush, push_task: str,
                       seed: int) -> np.ndarray:
    """The box's sideways offset over every episode (top), and the push test (bottom): the held box
    pushed along +y by the policy's and by the demonstrator's grasp, same condition and seed."""
    seconds = policy_push.steps * POLICY_PERIOD_S
    title = f"push {policy_push.force_n:.0f} N along +y for {seconds:.1f} s, {push_task} seed {seed}"
    return vstack([_drift_panel(runs), _push_panel(policy_push, demo_push, title)])


PROBE_RESETS_PER_TASK = 12
"""Resets per condition of the point probe: 4 of each of a task's 3 table positions."""


def fig_points_vs_box(probe: PointProbe, summary: dict, scale: int = 5) -> np.ndarray:
    """Each side's first-step points of every reset (dots, blue: box furthest to the robot's right,
    red: furthest to its left) over that side's image of the first reset, and the readout numbers
    of `summary` (`probe.summary()`, computed once for the figure and its JSON)."""
    import cv2

    y = probe.box_xy_m[:, 1]
    where = (y - y.min()) / max(float(np.ptp(y)), 1e-9)
    blue, red = np.array(PALETTE[0], float), np.array(PALETTE[3], float)
    tiles = []
    for s, side in enumerate(SIDES):
        tile = cv2.resize(probe.first_images[s], None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST)
        tile = (0.55 * tile + 0.45 * 255).astype(np.uint8)[:, :, ::-1].copy()  # faded, BGR for drawing
        size = tile.shape[0]
        for reset in np.argsort(where):
            colour = tuple(int(c) for c in ((1 - where[reset]) * blue + where[reset] * red)[::-1])
            for x, yy in probe.points[reset, s]:
                cv2.circle(tile, (int(x * size), int(yy * size)), 4, colour, -1)
        tile = tile[:, :, ::-1].copy()
        spread = np.asarray(summary["point_spread"][side])
        label = np.full((22, tile.shape[1], 3), 255, np.uint8)
        text(label, f"{side}: points move {np.median(spread):.3f} median, {spread.max():.3f} max", (4, 15), 0.42)
        tiles.append(vstack([label, tile], gap=0))
    body = hstack(tiles)
    header = np.full((44, body.shape[1], 3), 255, np.uint8)
    text(header, f"step-0 attention points, {len(probe.tasks)} resets, {len(set(probe.tasks))} conditions; "
                 f"box y {100 * y.min():+.0f} (blue) .. {100 * y.max():+.0f} cm (red)", (4, 16), 0.42)
    text(header, f"box y read from the points (linear, leave one out): RMS {100 * summary['box_y_readout_rms_m']:.1f} cm, "
                 f"spread {100 * summary['box_y_spread_m']:.1f} cm", (4, 36), 0.42)
    return vstack([header, body], gap=0)


REACH_STEPS = 80
"""Closed-loop steps of the reach probe: 8 s, by when TOMM's demonstrator has closed on every box."""


def fig_reach_vs_box(summary: dict) -> np.ndarray:
    """The reach probe's curves (`ReachProbe.summary()`) over its steps: each hand's sideways gain and
    the hands' width gain, policy (solid) against demonstrator (dashed), and the box's sideways
    position read from each LSTM's hidden state against the box's own spread."""
    def series(values, label, colour, dashed, scale=1.0):
        # A step with too few episodes still running is None in the summary: left out of the line.
        y = scale * np.array([np.nan if v is None else v for v in values], dtype=float)
        finite = np.isfinite(y)
        return (np.flatnonzero(finite), y[finite], label, colour, dashed)

    policy, demonstrator = summary["policy"], summary["demonstrator"]
    gains = [series(who["sideways_gain"][side], f"{name} {side}", PALETTE[i], name == "demonstrator")
             for name, who in (("policy", policy), ("demonstrator", demonstrator))
             for i, side in enumerate(SIDES)]
    panels = [line_plot(gains, "sideways: hand cm per cm of box", ylabel="1: follows the box", y_range=(-0.5, 1.5))]
    if policy["width_gain"] is not None:
        widths = [series(policy["width_gain"], "policy", PALETTE[2], False),
                  series(demonstrator["width_gain"], "demonstrator", PALETTE[2], True)]
        panels.append(line_plot(widths, "closing: hands' gap cm per cm of width", ylabel="1: fits the box",
                                y_range=(-0.5, 1.5)))
    steps = np.arange(summary["steps"])
    readouts = [(steps, np.full(len(steps), 100 * summary["box_y_spread_m"]), "box's own spread", (0, 0, 0), True)]
    readouts += [series(rms, key, PALETTE[(3 + i) % len(PALETTE)], False, scale=100)
                 for i, (key, rms) in enumerate(policy["state_box_y_readout_rms_m"].items())]
    panels.append(line_plot(readouts, "box y read from the LSTM states", ylabel="RMS cm, leave one out",
                            y_range=(0.0, 1.25 * 100 * summary["box_y_spread_m"])))
    body = hstack(panels)
    header = np.full((26, body.shape[1], 3), 255, np.uint8)
    text(header, f"the first {summary['steps']} closed-loop steps of {summary['resets']} resets "
                 f"(those of points_vs_box.png), the policy against the demonstrator", (4, 17), 0.42)
    return vstack([header, body], gap=0)


def push_test(policy, preprocessor, postprocessor, robot: str, task: str, seed: int,
              demonstrator: dict | None = None) -> tuple[SidePush, SidePush]:
    """The push test of one episode: (the policy's, the demonstrator's on the same seed; `demonstrator`:
    its env arguments, `training_data.demonstrator_settings`)."""
    from lerobot_hdpl.envs.registry import ENVS
    from lerobot_hdpl.envs.rollout import run_expert_episode

    policy_push, demo_push = SidePush(PUSH_FORCE_N[robot]), SidePush(PUSH_FORCE_N[robot])
    run_episode(policy, preprocessor, postprocessor, robot, task, seed,
                on_step=lambda _obs, _batch, _seconds, env: policy_push(env))
    env = ENVS[robot](task=task, **(demonstrator or {}))
    try:
        run_expert_episode(env, seed, on_step=demo_push)
    finally:
        env.close()
    return policy_push, demo_push


def write_grasps(runs: list[Rollout], demonstrations: dict, out: Path) -> None:
    """grasps.json / grasps.md: each episode's grasp numbers (experiments/grasp_stats.py) and their
    medians by outcome, the policy's beside the demonstrator's on the same seeds; over all conditions,
    then per condition (TOMM's box widths call for different closing)."""
    policy_rows = [{"task": r.task, "seed": r.seed, **r.grasp.summary(r.outcome)} for r in runs]
    demonstrator_rows = [{"task": task, "seed": seed, **trace.summary(outcome)}
                         for (task, seed), (trace, outcome) in demonstrations.items()]  # in the runs' order
    rows = {"policy": policy_rows, "demonstrator": demonstrator_rows}
    of_task = {t: {who: [r for r in rs if r["task"] == t] for who, rs in rows.items()}
               for t in dict.fromkeys(r.task for r in runs)}
    record = {who: {"by_outcome": by_outcome(rs), "by_task": {t: by_outcome(w[who]) for t, w in of_task.items()},
                    "episodes": rs}
              for who, rs in rows.items()}
    (out / "grasps.json").write_text(json.dumps(record, indent=2))
    sections = [f"## All conditions\n\n{markdown(policy_rows, demonstrator_rows)}"]
    sections += [f"## {t}\n\n{markdown(w['policy'], w['demonstrator'])}" for t, w in of_task.items()]
    (out / "grasps.md").write_text("\n".join(sections))
    print(f"[figures] {out / 'grasps.md'}")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", type=Path, required=True, help="hierarchical_sarnn checkpoint (pretrained_model folder)")
    parser.add_argument("--baseline", type=Path, default=None, help="single_sarnn checkpoint, for Fig. 8")
    parser.add_argument("--robot", choices=sorted(FIGURE_TASKS), required=True, help="which sim to run in")
    parser.add_argument("--episodes", type=int, default=3, help="closed-loop episodes per condition")
    parser.add_argument("--seed", type=int, default=2000, help="seed of the first episode")
    parser.add_argument("--out", type=Path, default=Path("outputs/figures"), help="output folder")
    add_filter_weight_arguments(parser, runs="--policy and --baseline")


def run(args: argparse.Namespace) -> int:
    overrides = filter_weight_overrides(args)
    # Both before any episode runs, so that a bad --baseline fails at once; Fig. 8's single_sarnn
    # runs with the same weights, as reproduce's tables ran it.
    policy, pre, post = load_policy(args.policy, overrides, command="figures")
    baseline = load_policy(args.baseline, overrides, command="figures") if args.baseline is not None else None
    runs = [rollout(policy, pre, post, args.robot, task, args.seed + i)
            for task in FIGURE_TASKS[args.robot] for i in range(args.episodes)]
    untaught = [r for r in runs if r.task == UNTAUGHT_TASK[args.robot]]
    # The demonstrator on every episode's seed, once: the lift-height and face-gap figures, the grasp
    # numbers. It grips and closes as the policy's training demonstrations did (an eased grip, a close
    # by touch), so that the policy is set beside the demonstrations it learned from.
    demonstrator = demonstrator_settings(args.policy)
    print(f"[figures] demonstrator: {', '.join(f'{k}={v}' for k, v in demonstrator.items()) or 'plain'}"
          f" ({'as the policy training dataset was recorded' if demonstrator else 'no collect record of the training dataset'})",
          flush=True)
    demonstrations = {(r.task, r.seed): demonstrator_grasp(args.robot, r.task, r.seed, demonstrator) for r in runs}
    written = {
        "fig5_attention.png": fig5_attention(untaught[0]),
        "fig6_force.png": fig6_force(untaught[0]),
        "fig7_pca_states.png": fig7_pca(runs),
        "lift_heights.png": fig_lift_heights(runs, demonstrations, UNTAUGHT_TASK[args.robot]),
        "face_gaps.png": fig_face_gaps(runs, demonstrations, UNTAUGHT_TASK[args.robot], args.robot),
    }
    # The push needs a lifted box: the first untaught episode that lifted it, else any that did.
    pushed = next((r for r in [*untaught, *runs] if r.lifted), untaught[0])
    pushes = push_test(policy, pre, post, args.robot, pushed.task, pushed.seed, demonstrator)
    written["sideways_drift.png"] = fig_sideways_drift(runs, *pushes, pushed.task, pushed.seed)
    if baseline is not None:
        base, base_pre, base_post = baseline
        single = [rollout(base, base_pre, base_post, args.robot, UNTAUGHT_TASK[args.robot], args.seed + i)
                  for i in range(args.episodes)]
        written[COMPARISON_FIGURE] = fig8_compare(untaught, single)
    probe, reach = probe_box(policy, pre, post, args.robot, FIGURE_TASKS[args.robot], PROBE_RESETS_PER_TASK,
                             args.seed, reach_steps=REACH_STEPS, demonstrator=demonstrator)
    probe_summary, reach_summary = probe.summary(), reach.summary()
    written["points_vs_box.png"] = fig_points_vs_box(probe, probe_summary)
    written["reach_vs_box.png"] = fig_reach_vs_box(reach_summary)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "points_vs_box.json").write_text(json.dumps(probe_summary, indent=2))
    (args.out / "reach_vs_box.json").write_text(json.dumps(reach_summary, indent=2))
    write_grasps(runs, demonstrations, args.out)
    for name, image in written.items():
        save_png(args.out / name, image)
        print(f"[figures] {args.out / name}")
    return 0

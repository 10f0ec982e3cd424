"""`lerobot-hdpl handover`: the scripted demonstrator drives up to a phase of its plan, then the policy.

    lerobot-hdpl handover --policy CKPT --robot tomm|airec [--task box_22cm]
        [--phases start contact lift mid_lift] [--trials 10] [--seed 1000] [--ease-grip | --no-ease-grip] [--out DIR]

Up to the handover the policy watches: it is given every observation and computes its command,
as in closed loop, so its recurrent state has followed the demonstrator's episode, but the robot
gets the demonstrator's command. From the handover step on, the policy drives. Handing over at
`start` is plain closed loop, the episodes `lerobot-eval` runs with the same seeds. Later
handovers tell which phase a policy cannot do itself: one that finishes the task when handed a
lift under way (`mid_lift`) but not when handed the squeezed box (`lift`) continues a lift
without starting one.

Phases (`envs.expert.PLAN_PHASES`, the control steps of each episode's own plan): start, contact
(both palms at the box, squeezing), lift (the squeeze done, the lift about to begin), mid_lift
(halfway up), hold, put_down, release, retract.

Each episode also records what the hands did first: how far they rose and how far they opened
away from the box faces over the `FIRST_MOVES_STEPS` steps after the handover (handed the squeezed
box, the demonstrator rises and does not open; at the release it opens).

The demonstrator relaxes its squeeze before letting go (`ease_grip`) when the policy's training
demonstrations did (`collect --ease-grip`, read from the dataset its train_config.json names), so
that before the handover the policy watches the kind of episode it learned from; `--ease-grip` or
`--no-ease-grip` decides instead.

Writes handover.json (every episode), handover.md (outcomes per phase) and handover.png.
"""

from __future__ import annotations

import argparse
import json
from collections.abc import Callable
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch

from lerobot_hdpl.datasets.collect import squeeze_depth_m
from lerobot_hdpl.envs.expert import PLAN_PHASES
from lerobot_hdpl.experiments.closed_loop import (GYM_IDS, add_filter_weight_arguments, filter_weight_overrides,
                                                  load_policy)
from lerobot_hdpl.experiments.tables import OUTCOMES, TEST_TASKS
from lerobot_hdpl.experiments.training_data import demonstrator_settings, trained_on_eased_grip

HANDOVER_PHASES = ("start", "contact", "lift", "mid_lift", "hold", "put_down", "release", "retract")
DEFAULT_PHASES = ("start", "contact", "lift", "mid_lift")
FIRST_MOVES_STEPS = 10
"""Over how many control steps after the handover the hands' first moves are measured (1 s)."""
FIRST_MOVES = ("rose_m", "opened_m")
"""The first moves each episode records: the two hands' mean rise and mean opening from the box faces."""

Driver = Callable[[dict], np.ndarray]
"""Who drives after the handover: the env observation -> the command (the action space's shape).
Called at every step, before the handover too, so that a policy's state follows the episode."""


def handover_step(phase_steps: dict[str, float], phase: str) -> int:
    """The first control step the policy drives when handed the robot at `phase` of this plan."""
    if phase == "start":
        return 0
    if phase == "mid_lift":
        return int(round(0.5 * (phase_steps["lift"] + phase_steps["hold"])))
    if phase not in PLAN_PHASES:
        raise ValueError(f"unknown handover phase {phase!r}; choose from {HANDOVER_PHASES}")
    return int(round(phase_steps[phase]))


def handover_episode(env: gym.Env, drive: Driver, seed: int, phase: str) -> dict:
    """One episode of `env` from `reset(seed)`: the demonstrator's commands before the handover
    step of `phase`, `drive`'s from it on. Returns the episode's outcome and where it ended."""
    obs, _ = env.reset(seed=seed)
    sim = env.unwrapped
    phase_steps = getattr(sim.expert, "phase_steps", None)
    if phase_steps is None and phase != "start":
        raise ValueError(f"{type(sim.expert).__name__} plans no phase_steps: only the handover at 'start' works")
    at = handover_step(phase_steps or {}, phase)
    step, done, info = 0, False, {}
    first_moves = dict.fromkeys(FIRST_MOVES)  # None: the episode ended before they were measured
    squeeze_n = None  # None: it ended before the handover (the demonstrator's squeeze tripped the force limit)
    while not done:
        if step == at:
            heights, gaps = sim.heights[:2].copy(), sim.face_gaps_m.copy()
            squeeze_n = float(np.mean(sim.box_hold_forces()))  # what the policy is handed
        command = drive(obs)
        if step < at:
            command = sim.expert_action()
        obs, _, terminated, truncated, info = env.step(command)
        step += 1
        done = terminated or truncated
        if step == at + FIRST_MOVES_STEPS and not done:  # privileged sim state, as the figures read it
            first_moves = dict(zip(FIRST_MOVES, (float(np.mean(sim.heights[:2] - heights)),
                                                 float(np.mean(sim.face_gaps_m - gaps))), strict=True))
    return {"seed": seed, "phase": phase, "handover_step": at, "outcome": info["outcome"],
            "both_grasped": bool(info["both_grasped"]), "lifted": bool(info["lifted"]),
            "end_reason": info["end_reason"], "squeeze_at_handover_n": squeeze_n, **first_moves}


def demonstrator_ease_grip(asked: bool | None, checkpoint: Path) -> tuple[bool, str]:
    """The demonstrator's `ease_grip` for handovers to `checkpoint`, and why: `asked` where given
    (True / False), else as the policy's training demonstrations were recorded, else off."""
    trained = trained_on_eased_grip(checkpoint)
    if asked is None:
        if trained is None:
            return False, "no collect record of the policy's training dataset tells otherwise"
        return trained[0], f"as the policy's training demonstrations in {trained[1]}"
    if trained is not None and trained[0] != asked:
        return asked, f"as asked, unlike the policy's training demonstrations in {trained[1]}"
    return asked, "as asked"


def policy_driver(policy, preprocessor, postprocessor) -> Driver:
    """A checkpoint as a `Driver`, through LeRobot's observation conversion and its own processors."""
    from lerobot.envs.utils import preprocess_observation

    @torch.no_grad()
    def drive(obs: dict) -> np.ndarray:
        return postprocessor(policy.select_action(preprocessor(preprocess_observation(obs))))[0].numpy()

    return drive


def summarize(episodes: list[dict], robot: str) -> list[dict]:
    """Per phase, in the order first met: trials, each outcome's count, both grasped, lifted, median
    handover step, and the median of the hands' first moves (None where no episode ran that long)."""
    rows = []
    for phase in dict.fromkeys(e["phase"] for e in episodes):
        mine = [e for e in episodes if e["phase"] == phase]
        row = {"phase": phase, "trials": len(mine),
               "handover_step_median": float(np.median([e["handover_step"] for e in mine]))}
        row.update({name: sum(e["outcome"] == name for e in mine) for name in OUTCOMES[robot]})
        row["both_grasped"] = sum(e["both_grasped"] for e in mine)
        row["lifted"] = sum(e["lifted"] for e in mine)
        squeezes = [e["squeeze_at_handover_n"] for e in mine if e.get("squeeze_at_handover_n") is not None]
        row["squeeze_at_handover_n_median"] = float(np.median(squeezes)) if squeezes else None
        for key in FIRST_MOVES:
            measured = [e[key] for e in mine if e.get(key) is not None]
            row[f"{key}_median"] = float(np.median(measured)) if measured else None
        rows.append(row)
    return rows


def markdown(rows: list[dict], robot: str, task: str, policy: str) -> str:
    names = OUTCOMES[robot]
    lines = [f"Handover on {robot} / {task}, policy `{policy}`: the demonstrator drives until the phase, then the policy.", "",
             "| handed over at | step (median) | " + " | ".join(names) + " | both grasped | lifted | "
             f"squeeze handed over (N per hand) | first {FIRST_MOVES_STEPS} steps: hands rose (cm) | hands opened (cm) |",
             "|---" * (len(names) + 7) + "|"]

    def one_decimal(value, scale=1.0):  # "-": not measured (the episode ended first)
        return "-" if value is None else f"{scale * value:.1f}"

    for r in rows:
        counts = " | ".join(f"{r[n]}/{r['trials']}" for n in names)
        lines.append(f"| {r['phase']} | {r['handover_step_median']:g} | {counts} | {r['both_grasped']} | {r['lifted']} "
                     f"| {one_decimal(r['squeeze_at_handover_n_median'])} | {one_decimal(r['rose_m_median'], 100)} "
                     f"| {one_decimal(r['opened_m_median'], 100)} |")
    return "\n".join(lines) + "\n"


def chart(rows: list[dict], robot: str, task: str) -> np.ndarray:
    from lerobot_hdpl.experiments.plots import OUTCOME_COLOURS, stacked_bars

    names = OUTCOMES[robot]
    fractions = [[[r[n] / r["trials"] for n in names]] for r in rows]
    return stacked_bars([r["phase"] for r in rows], [("P", "policy")], fractions,
                        [(n, OUTCOME_COLOURS[n]) for n in names], f"{robot} / {task}: outcome by handover phase")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--policy", type=Path, required=True, help="checkpoint (pretrained_model folder)")
    parser.add_argument("--robot", choices=sorted(TEST_TASKS), required=True, help="which sim to run in")
    parser.add_argument("--task", help="env task (default: the robot's first test condition, TOMM's untaught box)")
    parser.add_argument("--phases", nargs="+", choices=HANDOVER_PHASES, default=list(DEFAULT_PHASES),
                        help="where the policy takes over (start: plain closed loop)")
    parser.add_argument("--trials", type=int, default=10, help="episodes per phase (seeds seed .. seed + trials - 1)")
    parser.add_argument("--seed", type=int, default=1000, help="first episode seed (1000: the tables' trials)")
    parser.add_argument("--ease-grip", action=argparse.BooleanOptionalAction, default=None,
                        help="whether the demonstrator relaxes its squeeze before letting go (`collect --ease-grip`); "
                             "default: as the policy's training demonstrations were recorded")
    parser.add_argument("--squeeze-depth-mm", type=float, nargs=2, metavar=("LOW", "HIGH"),
                        help="the demonstrator's squeeze depth past the box faces, drawn per episode from LOW..HIGH mm "
                             "(default: as the policy's training demonstrations were recorded, `collect --squeeze-depth-mm`, "
                             "else its own, TOMM 14-24, AIREC 20-30): how firm a grasp a policy needs to lift")
    add_filter_weight_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("outputs/handover"), help="output folder")


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from lerobot_hdpl.experiments.plots import save_png

    if args.trials < 1:
        raise ValueError(f"--trials must be at least 1, got {args.trials}")
    task = args.task or TEST_TASKS[args.robot][0]
    # Batch-1 steps of these small models run fastest on one thread; one thread also keeps the
    # runs' floating point the same from machine to machine of the same CPU kind.
    torch.set_num_threads(1)
    overrides = filter_weight_overrides(args)
    policy, pre, post = load_policy(args.policy, overrides, command="handover")
    drive = policy_driver(policy, pre, post)
    ease_grip, why = demonstrator_ease_grip(args.ease_grip, args.policy)
    print(f"[handover] demonstrator: {'eases its squeeze before letting go' if ease_grip else 'firm grip to the release'}"
          f" ({why})", flush=True)
    # Otherwise the demonstrator records as the policy's training demonstrations were: how deep it
    # eases and squeezes, whether it closes by touch and how it hesitates (`training_data.demonstrator_settings`).
    demonstrator = {**demonstrator_settings(args.policy), "ease_grip": ease_grip}
    if args.squeeze_depth_mm is not None:
        demonstrator["squeeze_depth_m"] = squeeze_depth_m(args.squeeze_depth_mm)
    if not ease_grip:
        demonstrator.pop("eased_grip_depth_m", None)
    if demonstrator.get("guarded_close"):
        hesitation = demonstrator.get("close_hesitation_steps")
        hesitating = f", hesitating up to {hesitation:g} steps" if hesitation else ""
        by_force = ", squeezing to a felt force" if demonstrator.get("squeeze_by_force") else ""
        print(f"[handover] demonstrator: closes by touch from a fixed pre-grasp pose{hesitating}{by_force} "
              "(as the policy's training demonstrations, collect --guarded-close)", flush=True)
    env = gym.make(GYM_IDS[args.robot], task=task, **demonstrator)
    # The depth the env eases to: the recorded one, or its default where the data were not eased.
    eased_grip_depth_m = env.unwrapped.eased_grip_depth_m if ease_grip else None
    episodes = []
    try:
        with tqdm(total=len(args.phases) * args.trials, desc=f"handover {args.robot}/{task}", unit="ep") as bar:
            for phase in args.phases:
                for seed in range(args.seed, args.seed + args.trials):
                    policy.reset()
                    episodes.append(handover_episode(env, drive, seed, phase))
                    bar.update()
    finally:
        env.close()
    rows = summarize(episodes, args.robot)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "handover.json").write_text(json.dumps(
        {"policy": str(args.policy), "policy_overrides": overrides, "robot": args.robot, "task": task,
         "ease_grip": ease_grip, "ease_grip_why": why,
         "squeeze_depth_m": demonstrator.get("squeeze_depth_m"), "eased_grip_depth_m": eased_grip_depth_m,
         "guarded_close": bool(demonstrator.get("guarded_close")),
         "close_hesitation_steps": float(demonstrator.get("close_hesitation_steps", 0.0)),
         "squeeze_by_force": bool(demonstrator.get("squeeze_by_force")),
         "phases": rows, "episodes": episodes}, indent=1))
    table = markdown(rows, args.robot, task, str(args.policy))
    (args.out / "handover.md").write_text(table)
    save_png(args.out / "handover.png", chart(rows, args.robot, task))
    print(table)
    print(f"[handover] {args.out / 'handover.md'}")
    return 0

"""`lerobot-hdpl hold`: one hand held still for a moment in closed loop. Is the close paced by touch?

    lerobot-hdpl hold --policy CKPT --robot tomm [--task box_22cm] --hand right --from-step 36 --steps 3
        [--push-to-touch] [--seeds 1000 1001 1003 1004] [--out DIR]

Each seed runs twice, as `lerobot-eval` runs the policy (experiments/closed_loop.py): once as it
is, and once with one hand's commands replaced, for `--steps` control steps from `--from-step`,
by where that hand was measured when the hold began, so that it stays put while the other hand
and the policy's memory go on; then the policy drives it again. A close that ends at the touch the
palm senses is only delayed by a short hold; one paced by the demonstrations' timing, coupled
across the hands, is not made up for (docs/investigations.md, "Tested: one hand held still").
With `--push-to-touch` (TOMM) the hand is instead pushed on along its closing axis from `--from-step`
until its palm reads contact, kept just inside its face for `--steps` steps, and given back: does
the other hand finish a close that waits on this one's touch ("Pushed to the touch")?

Writes hold.json (every run), hold.md (per seed: outcome, each hand's touch step and closest gap
to its box face, without and with the hold) and hold.png (each hand's gap to its face, both
runs side by side, one row per seed).
"""

from __future__ import annotations

import argparse
import json
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from lerobot_hdpl.envs.description import SIDES  # the hands, as the env's action and state names begin
from lerobot_hdpl.envs.tomm import SIDE_SIGNS

PUSH_PAST_M = 0.003
"""A push aims this far past the face its palm's proximity sensor measures, so the palm meets it."""
PUSH_STEP_M = 0.01
"""The most a push moves its hand in one control step (the guarded demonstrator closes 0.8-1.2 cm)."""
PUSH_KEEP_M = 0.002
"""How far inside its face a pushed hand is kept once its palm reads contact."""
CONTACT_M = 0.001
"""A palm whose proximity reading is below this touches its face."""


def check_hand_and_steps(hand: str, from_step: int, steps: int) -> None:
    """A clear error for a hand that is not one of the env's sides, or a window that is no window."""
    if hand not in SIDES:
        raise ValueError(f"hand must be one of {SIDES}, got {hand!r}")
    if from_step < 0 or steps < 1:
        raise ValueError(f"a hold needs from_step >= 0 and steps >= 1, got from_step={from_step}, steps={steps}")


@dataclass
class HandHold:
    """A command filter (`closed_loop.CommandFilter`): one hand's commands held at its measured
    position for `steps` control steps from `from_step`; everything else passes through."""

    command_index: list[int]
    """The action entries of the held hand."""
    state_index: list[int]
    """The observation.state entries measuring those, in the same order."""
    from_step: int
    """The first control step whose command is replaced."""
    steps: int
    """How many control steps the hand is held."""
    held_at: np.ndarray | None = None
    """The measured position the hand is held at (None until the hold begins)."""

    @classmethod
    def for_hand(cls, hand: str, action_names: list[str], state_names: list[str], from_step: int,
                 steps: int) -> HandHold:
        """The hold of `hand` ('left' or 'right'): its commands are the action entries named
        `<hand>_...`, each matched to the state entry of the same name (TOMM: the hand's x, y, z;
        AIREC: its joints)."""
        check_hand_and_steps(hand, from_step, steps)
        commands = [i for i, name in enumerate(action_names) if name.startswith(f"{hand}_")]
        missing = [action_names[i] for i in commands if action_names[i] not in state_names]
        if not commands or missing:
            raise ValueError(f"cannot hold the {hand} hand: its commands {[action_names[i] for i in commands]} "
                             f"need state entries of the same names (missing: {missing or 'all'})")
        return cls(commands, [state_names.index(action_names[i]) for i in commands], from_step, steps)

    def holding(self, step: int) -> bool:
        return self.from_step <= step < self.from_step + self.steps

    def __call__(self, command: np.ndarray, obs: dict, step: int) -> np.ndarray:
        if self.holding(step):
            if self.held_at is None:
                self.held_at = np.asarray(obs["agent_pos"], dtype=command.dtype)[self.state_index].copy()
            command = command.copy()
            command[self.command_index] = self.held_at
        return command


@dataclass
class HandPush:
    """A command filter (`closed_loop.CommandFilter`): from `from_step`, one TOMM hand's command along
    its closing axis (y) sent past its box face by what its palm's proximity sensor reads, until the
    palm reads contact; then kept `PUSH_KEEP_M` inside for `steps` control steps and given back to the
    policy. Its x and z, and the other hand, stay the policy's."""

    command_index: int
    """The pushed hand's y command entry."""
    state_index: int
    """The observation.state entry measuring that y."""
    proximity_index: int
    """The observation.state entry of its palm's proximity sensor (m along the palm normal)."""
    inward: float
    """+1 or -1: which way along y the hand closes."""
    from_step: int
    """The first control step whose command is replaced."""
    steps: int
    """How many control steps the hand is kept on its face after its palm reads contact."""
    touched_at: int | None = None
    """The control step at which the palm first read contact (None until then)."""

    @classmethod
    def for_hand(cls, hand: str, action_names: list[str], state_names: list[str], from_step: int,
                 steps: int) -> HandPush:
        """The push of TOMM's `hand` ('left' or 'right'): its `<hand>_hand_y` command, measured by the
        state entry of that name, and its `<hand>_proximity` reading."""
        check_hand_and_steps(hand, from_step, steps)
        y, proximity = f"{hand}_hand_y", f"{hand}_proximity"
        missing = [f"command {y}"] * (y not in action_names) + [f"state {n}" for n in (y, proximity) if n not in state_names]
        if missing:
            raise ValueError(f"cannot push the {hand} hand to its face: a push needs a hand commanded along y "
                             f"and a palm proximity sensor (TOMM); missing {missing}")
        inward = -SIDE_SIGNS[SIDES.index(hand)]  # towards the box, against the side it stands on
        return cls(action_names.index(y), state_names.index(y), state_names.index(proximity), inward,
                   from_step, steps)

    def __call__(self, command: np.ndarray, obs: dict, step: int) -> np.ndarray:
        if step < self.from_step:
            return command
        state = np.asarray(obs["agent_pos"])
        proximity = float(state[self.proximity_index])
        if self.touched_at is None and proximity < CONTACT_M:
            self.touched_at = step
        if self.touched_at is None:
            past = min(proximity + PUSH_PAST_M, PUSH_STEP_M)
        elif step < self.touched_at + self.steps:
            past = PUSH_KEEP_M
        else:
            return command
        command = command.copy()
        command[self.command_index] = state[self.state_index] + self.inward * past
        return command


def held_episode(policy, pre, post, robot: str, task: str, seed: int, hold: HandHold | HandPush | None):
    """One closed-loop episode, with `hold` (or a push) if given: (outcome, the grasp trace, its summary row)."""
    from lerobot_hdpl.experiments.closed_loop import run_episode
    from lerobot_hdpl.experiments.grasp_stats import GraspTrace

    trace = GraspTrace()
    info, _ = run_episode(policy, pre, post, robot, task, seed, on_step=lambda obs, batch, s, env: trace.keep(env),
                          command_filter=hold)
    outcome = info["outcome"]
    return outcome, trace, trace.summary(outcome) | {"position_index": int(info["condition"]["position_index"])}


def _cells(row: dict) -> str:
    touch = "/".join("-" if t is None else str(t) for t in row["touch_steps"])
    return f"{row['outcome']} | {touch} | {'/'.join(f'{g:.1f}' for g in row['closest_face_gap_cm'])}"


def describe(hold: dict) -> str:
    """What was done to the hand, in words (`result["hold"]`)."""
    if hold["push_to_touch"]:
        return (f"{hold['hand']} hand pushed to its face from step {hold['from_step']}, "
                f"kept there {hold['steps']} steps")
    return f"{hold['hand']} hand held {hold['steps']} steps from step {hold['from_step']}"


def markdown(result: dict) -> str:
    hold = result["hold"]
    done = "pushed" if hold["push_to_touch"] else "held"
    lines = [f"# {describe(hold)}: {result['robot']} {result['task']}", "",
             f"Policy: `{result['policy']}`. Touch: the first step each hand is within 1 mm of its face "
             "(left/right; - never); closest: each hand's closest gap to its face before the lift, cm.", "",
             f"| seed | position | as it is | touch | closest cm | {done} | touch | closest cm |",
             "|---|---|---|---|---|---|---|---|"]
    for row in result["seeds"]:
        lines.append(f"| {row['seed']} | {row['position_index']} | {_cells(row['unheld'])} | {_cells(row['held'])} |")
    counts = {k: sum(r[k]["outcome"] == "success" for r in result["seeds"]) for k in ("unheld", "held")}
    lines += ["", f"Successes: {counts['unheld']} of {len(result['seeds'])} as it is, {counts['held']} {done}."]
    return "\n".join(lines) + "\n"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from lerobot_hdpl.experiments.closed_loop import add_filter_weight_arguments

    parser.add_argument("--policy", type=Path, required=True, help="a trained checkpoint (pretrained_model folder)")
    parser.add_argument("--robot", choices=["airec", "tomm"], required=True, help="which sim to run in")
    parser.add_argument("--task", default=None, help="env task (default: the robot's untaught test condition)")
    parser.add_argument("--hand", choices=SIDES, required=True, help="which hand to hold")
    parser.add_argument("--from-step", type=int, required=True, help="the first control step of the hold")
    parser.add_argument("--steps", type=int, default=3,
                        help="how many control steps (0.1 s each) to hold it (with --push-to-touch: to keep it on its face)")
    parser.add_argument("--push-to-touch", action="store_true",
                        help="TOMM: instead of holding the hand, push it on along y from --from-step until its palm reads "
                             "contact, keep it there --steps steps, then give it back to the policy")
    parser.add_argument("--seeds", type=int, nargs="+", default=[1000, 1001, 1003, 1004],
                        help="env seeds, each run without and with the hold (default: lerobot-eval's seeds 1000-1004 "
                             "that do not stand right of centre)")
    add_filter_weight_arguments(parser)
    parser.add_argument("--out", type=Path, default=Path("outputs/hold"), help="output folder")


def run(args: argparse.Namespace) -> int:
    import torch
    from tqdm import tqdm

    from lerobot_hdpl.envs import ENVS
    from lerobot_hdpl.experiments.closed_loop import filter_weight_overrides, load_policy
    from lerobot_hdpl.experiments.plots import hstack, save_png, vstack
    from lerobot_hdpl.experiments.tables import UNTAUGHT_TASK
    from lerobot_hdpl.figures import SENSING_RANGE_M, face_gap_panel

    task = args.task or UNTAUGHT_TASK[args.robot]
    robot_cls = ENVS[args.robot].robot_cls
    # made (and checked) before the policy loads: a bad hold is refused at once
    kind = HandPush if args.push_to_touch else HandHold
    planned = kind.for_hand(args.hand, list(robot_cls.action_names), list(robot_cls.state_names),
                            args.from_step, args.steps)
    what = {"hand": args.hand, "from_step": args.from_step, "steps": args.steps, "push_to_touch": args.push_to_touch}
    torch.set_num_threads(1)  # batch-1 steps of these small models run fastest on one thread
    overrides = filter_weight_overrides(args)
    policy, pre, post = load_policy(args.policy, overrides, command="hold")
    rows, panels = [], []
    for seed in tqdm(args.seeds, desc=describe(what), unit="seed"):
        hold = replace(planned)  # a fresh one per seed: held where this episode's hand is, or pushed until it touches
        outcome, trace, unheld = held_episode(policy, pre, post, args.robot, task, seed, None)
        held_outcome, held_trace, held = held_episode(policy, pre, post, args.robot, task, seed, hold)
        if args.push_to_touch:
            held["pushed_touch_step"] = hold.touched_at
        else:
            held["held_at"] = None if hold.held_at is None else hold.held_at.round(4).tolist()
        rows.append({"seed": seed, "position_index": unheld["position_index"], "unheld": unheld, "held": held})
        panels.append(hstack([
            face_gap_panel(trace, f"seed {seed}, as it is: {outcome}", SENSING_RANGE_M.get(args.robot)),
            face_gap_panel(held_trace, f"{describe(what)}: {held_outcome}", SENSING_RANGE_M.get(args.robot)),
        ]))
    result = {"policy": str(args.policy), "policy_overrides": overrides, "robot": args.robot, "task": task,
              "hold": what, "seeds": rows}
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "hold.json").write_text(json.dumps(result, indent=2))
    (args.out / "hold.md").write_text(markdown(result))
    save_png(args.out / "hold.png", vstack(panels))
    print((args.out / "hold.md").read_text())
    print(f"[hold] {args.out / 'hold.md'} {args.out / 'hold.json'} {args.out / 'hold.png'}")
    return 0

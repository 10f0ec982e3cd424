"""`lerobot-hdpl demo`: the README's main job, a short end-to-end run on this machine.

1. renders one scripted expert episode of each simulated robot to a PNG contact sheet (and mp4),
2. records the paper's 24 TOMM demonstrations (`lerobot-hdpl collect`),
3. trains `hierarchical_sarnn` briefly with the installed `lerobot-train`,
4. evaluates it with the installed `lerobot-eval` on the untaught 22 cm box and prints the
   outcome counts (success / force error / fail) beside the paper's Table I.

A demo budget is far below the paper's 1000 epochs: its counts show the pipeline working, not
the result (`lerobot-hdpl reproduce` is the experiment).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from pathlib import Path

from lerobot_hdpl.experiments.budgets import BUDGETS


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", type=Path, default=Path("outputs/demo"), help="output folder")
    parser.add_argument("--sheets-only", action="store_true", help="only render the scripted contact sheets")
    parser.add_argument("--steps", type=int, default=None, help=f"training steps (default {BUDGETS['demo'].steps})")
    parser.add_argument("--trials", type=int, default=None, help=f"evaluation episodes (default {BUDGETS['demo'].trials})")
    parser.add_argument("--quiet", action="store_true", help="do not stream lerobot-train / lerobot-eval output")


def run(args: argparse.Namespace) -> int:
    from lerobot_hdpl.envs.contact_sheet import render_contact_sheets

    start = time.perf_counter()
    sheets = render_contact_sheets(args.out / "sheets")
    for path in sheets:
        print(f"[demo] scripted episode: {path}")
    if args.sheets_only:
        return 0

    from lerobot_hdpl.reproduce import reproduce

    demo = BUDGETS["demo"]
    budget = dataclasses.replace(demo, steps=args.steps or demo.steps, trials=args.trials or demo.trials)
    results = reproduce("tomm", budget, args.out, policies=["hierarchical_sarnn"], quiet=args.quiet)
    for result in results:
        counts = result.counts()
        print(f"[demo] hierarchical_sarnn on the untaught 22 cm box, {result.trials} trials: "
              + ", ".join(f"{name} {n}" for name, n in counts.items())
              + f"  (paper, Table I: success 5, force_error 3, fail 2 of 10; demo budget {budget.steps} steps)")
    print(f"[demo] done in {time.perf_counter() - start:.0f} s; everything is under {args.out}")
    return 0

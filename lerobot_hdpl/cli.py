"""`lerobot-hdpl`: what LeRobot's own commands do not cover.

Each subcommand lives in the module that owns its idea; this file only wires them (`--help`
lists them, from `SUBCOMMANDS`).
"""

from __future__ import annotations

import argparse
import importlib
import sys

# What `lerobot-hdpl --help` says first; the module docstring above is for readers of this file.
DESCRIPTION = ("Hierarchical Deep Predictive Learning for LeRobot: what LeRobot's own commands (lerobot-train, "
               "lerobot-eval, lerobot-record, lerobot-replay, lerobot-rollout) do not cover.")

# subcommand -> (module, help). The module provides add_arguments(parser) and run(args) -> int.
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "demo": ("lerobot_hdpl.demo", "short end-to-end demo: scripted episodes, then collect -> train -> eval"),
    "collect": ("lerobot_hdpl.datasets.collect", "record the paper's demonstration protocol as a LeRobotDataset"),
    "reproduce": ("lerobot_hdpl.reproduce", "train and evaluate both policies, write Table I / Table II"),
    "figures": ("lerobot_hdpl.figures", "draw the paper's Figs. 5-8 (and the hands' lift heights, the box's sideways drift) from a checkpoint"),
    "open-loop": ("lerobot_hdpl.experiments.open_loop", "feed recorded episodes through a SARNN checkpoint: each side's errors and attention points"),
    "handover": ("lerobot_hdpl.experiments.handover", "the demonstrator drives up to a phase of the task, then the policy: which phase does it fail at"),
    "hold": ("lerobot_hdpl.experiments.hand_hold", "hold one hand still for a moment in closed loop, or push it on to its face: is the close paced by touch or by time"),
}


def main(argv: list[str] | None = None) -> int:
    import lerobot_hdpl  # noqa: F401  (headless rendering choice and registrations)

    parser = argparse.ArgumentParser(prog="lerobot-hdpl", description=DESCRIPTION)
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (module_name, help_text) in SUBCOMMANDS.items():
        module = importlib.import_module(module_name)
        sub_parser = sub.add_parser(name, help=help_text, description=help_text)
        module.add_arguments(sub_parser)
        sub_parser.set_defaults(func=module.run)
    args = parser.parse_args(argv)
    return int(args.func(args) or 0)


if __name__ == "__main__":
    sys.exit(main())

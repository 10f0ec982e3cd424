"""What the policy benchmarks' JSON says about the machine they ran on, and how it is written.

Figures from a shared 2-core machine move with its load, so each result file carries the load
average, the CPU count, the torch threads and whether the CPU runs bf16 fast, beside the figures
(bench_policy_latency.py and bench_policy_train.py import it as the module beside them).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import torch

from lerobot_hdpl.policies.sarnn.core import cpu_runs_bf16


def write_report(out: str | Path, threads: int, figures: dict) -> None:
    """Write `figures` as JSON at `out`, between the machine's load, CPUs and torch threads and its torch and bf16."""
    payload = {
        "load_average_1_5_15_min": os.getloadavg(),
        "cpu_count": os.cpu_count(),
        "threads": threads,
        **figures,
        "torch": torch.__version__,
        "cpu_runs_bf16": cpu_runs_bf16(),
    }
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    Path(out).write_text(json.dumps(payload, indent=2))
    print(f"wrote {out}")

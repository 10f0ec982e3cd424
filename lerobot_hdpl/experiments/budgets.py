"""Training and evaluation budgets of the reproduction, stated once so every policy gets the same."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Budget:
    """What one reproduction run spends per policy."""

    name: str
    """Label printed in the tables and the README."""
    steps: int
    """Optimizer steps of lerobot-train per policy."""
    batch_size: int
    """Episodes (or windows) per optimizer step."""
    trials: int
    """Evaluation episodes per test condition (the paper: 10)."""
    episodes: int | None
    """Demonstrations to record (the protocol's first N episodes); None: the paper's whole set."""


# One optimizer step on 8 whole TOMM episodes (8 x 180 frames, both images) takes about 10 s on
# the 2-core development machine (lerobot-train, 2 threads): ~144 frames/s.
BUDGETS = {
    # The paper trains for 1000 epochs (TOMM: 3000 steps of 8 episodes, `configs/*_paper.json`).
    # On a 2-core CPU that is ~8 h per policy, so the default stops at 240 steps (80 TOMM epochs,
    # 40 AIREC epochs, ~40 min per policy) for one robot's reproduction to fit in about 90 minutes.
    "full": Budget("full", steps=240, batch_size=8, trials=10, episodes=None),
    "paper": Budget("paper", steps=3000, batch_size=8, trials=10, episodes=None),
    # The README's main job: ~8 minutes of training, enough to see the pipeline work end to end.
    "demo": Budget("demo", steps=50, batch_size=8, trials=10, episodes=None),
    # A smoke test of the whole pipeline (used by the test suite); its numbers are not results.
    "quick": Budget("quick", steps=4, batch_size=2, trials=2, episodes=4),
}

"""Training and evaluation budgets of the reproduction, stated once so every policy gets the same."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Budget:
    """What one reproduction run spends per policy, and the training recipe both policies share."""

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
    learning_rate: float = 1e-3
    """Adam learning rate of both policies."""
    image_loss_pair_fraction: float = 1.0
    """Share of frame pairs the next-image loss is computed on each step (1.0: all, the reference)."""
    activation_checkpointing: bool = True
    """Recompute conv activations in backward (needed to fit big batches; costs ~25% time)."""
    cosine_decay: bool = False
    """Decay the learning rate to a tenth along a cosine over the run (False: constant, as the paper)."""
    input_noise_std: float | None = None
    """Std of the Gaussian noise added to the SARNN inputs in training ([0, 1] units; None: the policies' default)."""
    state_noise_std: float | None = None
    """Std of the training noise on the SARNN states alone (None: the policies' default, `input_noise_std`)."""
    state_feedback_weight: float | None = None
    """Share of the SARNN's own predicted state in its training state input (None: the policies' default, 0: teacher forcing)."""
    state_feedback_motion_weight: float | None = None
    """That share for each side's motion entries alone (None: the policies' default, `state_feedback_weight`)."""
    temperature: float | None = None
    """Spatial-softmax temperature of both SARNN policies (None: the policies' default, the reference's 1e-4)."""
    temperature_anneal_from: float | None = None
    """Temperature both SARNN policies start training at, annealed to `temperature` (None: no anneal, the reference)."""
    action_offset_from_state: bool | None = None
    """Both SARNN policies read their commands out as offsets from the measured state (None: the policies' default, off: the reference)."""
    action_offset_entries: list[int] | None = None
    """Which entries of each side's command are those offsets (None: the policies' default, all of them)."""
    baseline_steps: int = 3000
    """lerobot-train steps of the ACT / Diffusion baselines (their own recipe: LeRobot's defaults)."""
    baseline_batch_size: int = 8
    """Frames (each with its action chunk) per baseline step: LeRobot's default batch size."""
    baseline_toy_size: bool = False
    """Shrink ACT's transformer and Diffusion's U-Net to toy size (the smoke test's disk and time)."""


# Budget fields that override a SARNN config field of the same name when set (None: the config's default).
SARNN_FIELD_OVERRIDES = (
    "input_noise_std", "state_noise_std", "state_feedback_weight", "state_feedback_motion_weight", "temperature",
    "temperature_anneal_from", "action_offset_from_state", "action_offset_entries",
)

# The paper trains 1000 epochs at the reference's Adam learning rate 1e-3; on a 2-core CPU that is
# about 8 h per policy (one step of 8 whole TOMM episodes takes ~10 s, ~144 frames/s). The CPU
# budget spends the same compute on many more, smaller steps: 2 episodes per step at 3e-3, the
# image loss on a random quarter of the frame pairs (the conv codec is half of a step's cost), no
# activation checkpointing (a 2-episode batch fits in ~3 GB), and a cosine decay of the learning rate
# so that the last checkpoint, the one evaluated, is not caught mid-oscillation. Measured with the two policies
# training side by side on the 2 cores (one thread each): ~2.5-3 s per step. At batch 8 and 1e-3
# the policies had not left the copy-the-current-pose regime after 120 steps (0/10, hands
# stalled short of the box); at 2 episodes and 3e-3 they started reaching the box after 150-500.
CPU_RECIPE = dict(learning_rate=3e-3, image_loss_pair_fraction=0.25, activation_checkpointing=False, cosine_decay=True)

# The baselines keep LeRobot's own recipe (batch 8, their default optimizers). 3000 steps is about the
# wall clock of the SARNN pair here (ACT ~0.9 s, the smaller Diffusion U-Net ~0.75 s per step, one
# thread each side by side): 24k sampled frames, 3.3 AIREC epochs, against the SARNN's 42.
BUDGETS = {
    # The default of `lerobot-hdpl reproduce`: about 40 min of training per robot for both policies.
    "full": Budget("full", steps=1000, batch_size=2, trials=10, episodes=None, **CPU_RECIPE),
    # The paper's 1000 epochs at its recipe (TOMM: 3000 steps of 8 episodes, `configs/*_paper.json`).
    "paper": Budget("paper", steps=3000, batch_size=8, trials=10, episodes=None, baseline_steps=100_000),
    # The README's main job: a few minutes of training, enough to see the pipeline work end to end.
    "demo": Budget("demo", steps=100, batch_size=2, trials=10, episodes=None, baseline_steps=300, **CPU_RECIPE),
    # A smoke test of the whole pipeline (used by the test suite); its numbers are not results.
    "quick": Budget("quick", steps=4, batch_size=2, trials=2, episodes=4, baseline_steps=4,
                    baseline_toy_size=True, **CPU_RECIPE),
}

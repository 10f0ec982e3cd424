"""LeRobot's own ACT and Diffusion Policy as baselines on the paper's datasets (its future work).

They train on the same LeRobotDataset, with the same seed, through the same `lerobot-train`, and
are evaluated by the same `lerobot-eval` on the same conditions as the two SARNN policies. Their
flags keep LeRobot's defaults (optimizer, learning rate, schedule, batch size, architecture)
except where a default cannot run here or does not fit a 10 Hz task; each change says why.
"""

from __future__ import annotations

from lerobot_hdpl.experiments.budgets import Budget

BASELINE_POLICIES = ("act", "diffusion")

# Only the changes from LeRobot's defaults, per policy.
BASELINE_FLAGS: dict[str, tuple[str, ...]] = {
    "act": (
        # The default loads ImageNet ResNet-18 weights from torchvision: a download at run time.
        "--policy.pretrained_backbone_weights=null",
        # ACT's chunk of 100 steps is 2 s at ALOHA's 50 Hz; the same 2 s at the paper's 10 Hz is
        # 20 steps (100 would run half an AIREC episode open loop).
        "--policy.chunk_size=20",
        "--policy.n_action_steps=20",
    ),
    "diffusion": (
        "--policy.pretrained_backbone_weights=null",  # as for ACT: no download
        # The default U-Net (512, 1024, 2048; 279M parameters) takes 5.6 s per batch-8 step on this
        # 2-core machine; the Diffusion Policy paper's smaller one (41M in all here) takes 0.75 s.
        "--policy.down_dims=[128,256,512]",
        # The Diffusion Policy paper's CNN horizon for 10 Hz tasks: 16 predicted, 8 executed.
        "--policy.horizon=16",
        "--policy.n_action_steps=8",
        # 10 DDIM denoising steps at inference instead of 100 DDPM ones (same training objective).
        "--policy.noise_scheduler_type=DDIM",
        "--policy.num_inference_steps=10",
    ),
}

# Toy sizes for the smoke test (`Budget.baseline_toy_size`): the ResNet-18 stays (ACT and Diffusion
# take only torchvision ResNets), the rest shrinks, so one checkpoint with its Adam state is ~130 MB
# instead of ~620 MB (ACT) and ~490 MB (Diffusion). Not a configuration to report results from.
TOY_SIZE_FLAGS: dict[str, tuple[str, ...]] = {
    "act": (
        "--policy.dim_model=64",
        "--policy.n_heads=2",
        "--policy.dim_feedforward=128",
        "--policy.n_encoder_layers=1",
        "--policy.n_vae_encoder_layers=1",
        "--policy.latent_dim=8",
    ),
    "diffusion": (
        "--policy.use_separate_rgb_encoder_per_camera=false",  # one ResNet for both cameras
        "--policy.down_dims=[32,64,128]",
        "--policy.diffusion_step_embed_dim=32",
    ),
}


def baseline_train_arguments(policy: str, budget: Budget) -> list[str]:
    """lerobot-train flags of a baseline: its changes from LeRobot's defaults, the local dataset offline."""
    if policy not in BASELINE_FLAGS:
        raise ValueError(f"unknown baseline policy {policy!r}; expected one of {BASELINE_POLICIES}")
    toy_size = TOY_SIZE_FLAGS[policy] if budget.baseline_toy_size else ()
    return [*BASELINE_FLAGS[policy], *toy_size, "--dataset.revision=main",
            f"--log_freq={max(1, min(100, budget.baseline_steps // 10))}"]

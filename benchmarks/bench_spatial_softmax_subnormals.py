"""Training-step time of `hierarchical_sarnn` as its spatial softmax sharpens: subnormal floats.

    .venv/bin/python benchmarks/bench_spatial_softmax_subnormals.py                 # 40 steps, T 1e-4 and 0.01
    .venv/bin/python benchmarks/bench_spatial_softmax_subnormals.py --steps 60 --threads 1

Trains a freshly initialised policy on one real AIREC demonstration (its 151 frames, twice as a
batch of 2, the reproduction's recipe: Adam 3e-3, a quarter of the image pairs) for `--steps` steps,
for each temperature, with `SpatialSoftmax`'s cut of negligible weights as shipped and with it
switched off (`NEGLIGIBLE_LOGIT_GAP` = inf, the plain softmax). As training sharpens the feature
maps, a plain softmax at temperature 0.01 leaves many weights below float32's smallest normal number,
and every operation on such subnormals is many times slower on x86. Prints the mean step time over
the first and the last 5 steps and the loss at the last step (the cut must not change it), and
writes JSON (default benchmarks/results/bench_spatial_softmax_subnormals.json). Not a test.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

import lerobot_hdpl  # noqa: F401  (before MuJoCo: its EGL setup)
from lerobot_hdpl.envs.registry import ENVS
from lerobot_hdpl.envs.rollout import run_expert_episode
from lerobot_hdpl.policies.sarnn import layers
from lerobot_hdpl.policies.sarnn.synthetic import make_policy, sequence_batch

STATE_DIM, ACTION_DIM, CROP = 28, 12, 64  # AIREC


def demonstration_batch(seed: int) -> dict:
    """One AIREC demonstration's frames and random state/action of its length, as a batch of 2."""
    env = ENVS["airec"](task="cardboard")
    try:
        episode = run_expert_episode(env, seed, keep_frames=True)
    finally:
        env.close()
    frames = torch.from_numpy(np.stack(episode.frames)).float().div(255).permute(0, 3, 1, 2)
    steps = len(frames)
    batch = sequence_batch(b=2, t=steps, state_dim=STATE_DIM, action_dim=ACTION_DIM, image=(3, CROP, CROP))
    batch["observation.images.left"] = frames[:, :, :, :CROP][None].repeat(2, 1, 1, 1, 1)
    batch["observation.images.right"] = frames[:, :, :, CROP:][None].repeat(2, 1, 1, 1, 1)
    return batch


def train_steps(batch: dict, temperature: float, steps: int, seed: int) -> tuple[list[float], float]:
    torch.manual_seed(seed)
    policy = make_policy(state_dim=STATE_DIM, action_dim=ACTION_DIM, image=(3, CROP, CROP), temperature=temperature,
                         sequence_length=batch["action"].shape[1], image_loss_pair_fraction=0.25,
                         activation_checkpointing=False)
    policy.train()
    optimizer = torch.optim.Adam(policy.parameters(), lr=3e-3)
    times, loss = [], float("nan")
    for _ in range(steps):
        start = time.perf_counter()
        total, _ = policy.forward(batch)
        optimizer.zero_grad()
        total.backward()
        optimizer.step()
        times.append(time.perf_counter() - start)
        loss = total.item()
    return times, loss


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=40, help="training steps per variant (>= 10)")
    p.add_argument("--threads", type=int, default=2, help="torch intra-op threads")
    p.add_argument("--temperatures", type=float, nargs="+", default=[1e-4, 1e-2])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "bench_spatial_softmax_subnormals.json"))
    args = p.parse_args()
    if args.steps < 10:
        raise SystemExit(f"--steps must be at least 10 (first and last 5 are reported), got {args.steps}")
    torch.set_num_threads(args.threads)
    batch = demonstration_batch(args.seed)
    shipped_gap = layers.NEGLIGIBLE_LOGIT_GAP
    rows = []
    for temperature in args.temperatures:
        for cut in (True, False):
            layers.NEGLIGIBLE_LOGIT_GAP = shipped_gap if cut else float("inf")
            times, loss = train_steps(batch, temperature, args.steps, args.seed)
            rows.append({"temperature": temperature, "negligible_weights_cut": cut, "threads": args.threads,
                         "first5_s": float(np.mean(times[:5])), "last5_s": float(np.mean(times[-5:])),
                         "final_loss": loss, "steps": args.steps})
            r = rows[-1]
            print(f"T={temperature:g} cut={'on ' if cut else 'off'}: step {r['first5_s']:.2f} s (first 5) -> "
                  f"{r['last5_s']:.2f} s (last 5), loss {loss:.6f}", flush=True)
    layers.NEGLIGIBLE_LOGIT_GAP = shipped_gap
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(rows, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()

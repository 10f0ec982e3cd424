"""Training throughput and memory of `hierarchical_sarnn`: batched encoders vs a per-step fp32 loop.

    .venv/bin/python benchmarks/bench_policy_train.py            # 24 episodes x 180 steps, 1 thread
    .venv/bin/python benchmarks/bench_policy_train.py --episodes 4 --steps 60 --threads 2

Variants, each in its own child process so that its peak RSS is its own:
- `batched-bf16` / `batched-fp32`: the policy's training forward (`policy.forward`): encoders and
  decoders on all B x T frames at once in cache-sized chunks with activation checkpointing, LSTM input
  projections precomputed, only the recurrence sequential; convs in bf16 autocast or fp32.
- `per-step-fp32`: the same model trained the way the reference SARNN trains: for each time step the
  whole model (both encoders, LSTMs, heads, decoder) on that step's batch, fp32, NCHW, all activations
  kept for one backward at the end. It cannot hold 24 x 180 frames in 24 GB, so it runs on the same 24
  episodes over `--ref-steps` steps (its frames/s does not depend on T; its memory grows linearly in T,
  so the full-length figure is extrapolated and labelled as such).
Also: bf16 accuracy (loss and gradient agreement with fp32 on one batch).
Prints a table and writes JSON (default benchmarks/results/bench_policy_train.json). Not a test.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import torch

from lerobot_hdpl.policies.sarnn.core import SIDES, masked_mse, to_unit_range
from lerobot_hdpl.policies.sarnn.synthetic import make_policy, sequence_batch


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def per_step_reference_loss(policy, batch) -> torch.Tensor:
    """The reference SARNN's training loop: the whole model called once per time step, fp32."""
    core = policy.model
    cfg = policy.config
    state = to_unit_range(batch["observation.state"])
    action = to_unit_range(batch["action"])
    images = {s: batch[f"observation.images.{s}"] for s in SIDES}
    noisy_state = state + torch.randn_like(state) * cfg.input_noise_std
    noisy_images = {s: x + torch.randn_like(x) * cfg.input_noise_std for s, x in images.items()}
    b, t = state.shape[:2]
    rec = core.initial_state(b, state.device)
    enc, pred_pts, pred_state, pred_action, pred_img = [], [], [], [], []
    for step in range(t):
        pts, feats = {}, {}
        for s in SIDES:
            pts[s], _ = core.vision[s].encode_points(noisy_images[s][:, step])
            feats[s] = core.vision[s].encode_features(noisy_images[s][:, step])
        sides = core._split_state(noisy_state[:, step])
        x = {s: torch.cat([pts[s].flatten(-2), sides[s]], -1) for s in SIDES}
        h_l, h_r, rec, _ = core.recurrent_step(core.project_inputs(x["left"], x["right"]), rec)
        outs = {"left": core.heads["left"](h_l), "right": core.heads["right"](h_r)}
        enc.append(pts)
        pred_pts.append({s: outs[s][2] for s in SIDES})
        pred_state.append({s: outs[s][0] for s in SIDES})
        pred_action.append(core._merge_action(outs["left"][1], outs["right"][1]))
        pred_img.append({s: core.vision[s].decode(feats[s], outs[s][2]) for s in SIDES})
    valid = ~batch["observation.state_is_pad"][:, 1:]
    target_state = core._split_state(state)
    loss = 0.0
    for s in SIDES:
        ps = torch.stack([p[s] for p in pred_state[:-1]], 1)
        loss = loss + cfg.state_loss_weight * masked_mse(ps, target_state[s][:, 1:], valid) / 2
        pp = torch.stack([p[s] for p in pred_pts[:-1]], 1)
        ep = torch.stack([e[s] for e in enc[1:]], 1)
        loss = loss + cfg.point_loss_weight * masked_mse(pp, ep, valid) / 2
        pi = torch.stack([p[s] for p in pred_img[:-1]], 1)
        loss = loss + cfg.image_loss_weight * masked_mse(pi, images[s][:, 1:], valid) / 2
    loss = loss + cfg.action_loss_weight * masked_mse(
        torch.stack(pred_action, 1), action, ~batch["action_is_pad"]
    )
    return loss


def child(args) -> dict:
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    variant = args.child
    t = args.ref_steps if variant == "per-step-fp32" else args.steps
    policy = make_policy(
        "hierarchical_sarnn", sequence_length=max(t, 2), train_bf16=(variant == "batched-bf16")
    )
    policy.train()
    opt = torch.optim.Adam(policy.parameters(), lr=1e-3, eps=1e-7)
    batch = sequence_batch(b=args.episodes, t=t)
    # Warm up oneDNN's kernels on a small batch (not timed, not in the peak figure's way).
    warm = sequence_batch(b=2, t=4)
    for _ in range(2):
        loss = (
            per_step_reference_loss(policy, warm) if variant == "per-step-fp32" else policy.forward(warm)[0]
        )
        loss.backward()
        opt.zero_grad()
    rss_before = _peak_rss_mb()
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        if variant == "per-step-fp32":
            loss = per_step_reference_loss(policy, batch)
        else:
            loss, _ = policy.forward(batch)
        loss.backward()
        opt.step()
        opt.zero_grad()
        times.append(time.perf_counter() - start)
    frames = args.episodes * t
    best = min(times)
    return {
        "variant": variant,
        "episodes": args.episodes,
        "steps": t,
        "frames_per_batch": frames,
        "images_per_batch": 2 * frames,
        "threads": args.threads,
        "seconds_per_batch": times,
        "frames_per_s": frames / best,
        "peak_rss_mb": _peak_rss_mb(),
        "peak_rss_mb_before_timed": rss_before,
        "loss": float(loss),
    }


def bf16_accuracy(threads: int) -> dict:
    """Loss and gradient agreement of bf16-autocast convs with fp32 on one batch (same noise)."""
    torch.set_num_threads(threads)
    batch = sequence_batch(b=4, t=30, seed=3)
    grads, losses = {}, {}
    for bf in (False, True):
        torch.manual_seed(0)
        policy = make_policy("hierarchical_sarnn", sequence_length=30, train_bf16=bf)
        policy.train()
        torch.manual_seed(1)
        loss, info = policy.forward(batch)
        loss.backward()
        grads[bf] = torch.cat([p.grad.flatten() for p in policy.parameters() if p.grad is not None])
        losses[bf] = info | {"total": float(loss.detach())}
    cos = torch.nn.functional.cosine_similarity(grads[False], grads[True], dim=0).item()
    rel = {
        k: abs(losses[True][k] - losses[False][k]) / max(abs(losses[False][k]), 1e-12) for k in losses[False]
    }
    return {"grad_cosine_bf16_vs_fp32": cos, "relative_loss_difference": rel}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--episodes", type=int, default=24)
    p.add_argument("--steps", type=int, default=180)
    p.add_argument("--ref-steps", type=int, default=12, help="time steps of the per-step reference run")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--variants", default="batched-bf16,batched-fp32,per-step-fp32")
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "bench_policy_train.json"))
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child:
        print(json.dumps(child(args)))
        return

    results = []
    for variant in args.variants.split(","):
        cmd = [sys.executable, __file__, "--child", variant] + [
            f"--{k.replace('_', '-')}={getattr(args, k)}"
            for k in ("episodes", "steps", "ref_steps", "threads", "repeats")
        ]
        out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip().splitlines()[-1]
        r = json.loads(out)
        if variant == "per-step-fp32":
            growth = (r["peak_rss_mb"] - r["peak_rss_mb_before_timed"]) / r["frames_per_batch"]
            r["extrapolated_peak_rss_mb_at_full_length"] = (
                r["peak_rss_mb_before_timed"] + growth * args.episodes * args.steps
            )
        results.append(r)
        print(
            f"{variant:14s} {r['episodes']}x{r['steps']} frames  {r['frames_per_s']:8.1f} frames/s  "
            f"peak RSS {r['peak_rss_mb']:8.0f} MB"
            + (
                f"  (at {args.episodes}x{args.steps}: ~{r['extrapolated_peak_rss_mb_at_full_length']:.0f} MB extrapolated)"
                if "extrapolated_peak_rss_mb_at_full_length" in r
                else ""
            ),
            flush=True,
        )
    by = {r["variant"]: r for r in results}
    summary = {}
    if "per-step-fp32" in by:
        for v in ("batched-bf16", "batched-fp32"):
            if v in by:
                summary[f"speedup_{v}_vs_per_step_fp32"] = (
                    by[v]["frames_per_s"] / by["per-step-fp32"]["frames_per_s"]
                )
                print(f"speed-up {v} vs per-step fp32: {summary[f'speedup_{v}_vs_per_step_fp32']:.1f}x")
    if "batched-bf16" in by and "batched-fp32" in by:
        summary["speedup_bf16_vs_fp32"] = (
            by["batched-bf16"]["frames_per_s"] / by["batched-fp32"]["frames_per_s"]
        )
    acc = bf16_accuracy(args.threads)
    print(
        f"bf16 vs fp32: gradient cosine {acc['grad_cosine_bf16_vs_fp32']:.5f}, relative loss difference "
        + ", ".join(
            f"{k} {v:.2e}" for k, v in acc["relative_loss_difference"].items() if k != "point_loss_weight"
        )
    )
    payload = {
        "load_average_1_5_15_min": os.getloadavg(),
        "cpu_count": os.cpu_count(),
        "results": results,
        "summary": summary,
        "bf16_accuracy": acc,
        "torch": torch.__version__,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(payload, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()

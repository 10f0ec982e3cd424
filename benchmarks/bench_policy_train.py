"""Training throughput and memory of `hierarchical_sarnn`: batched encoders vs a per-step fp32 loop.

    .venv/bin/python benchmarks/bench_policy_train.py            # 24 episodes x 180 steps, 1 thread
    .venv/bin/python benchmarks/bench_policy_train.py --episodes 4 --steps 60 --threads 2

Speed: the variants train on the same 24-episode batch (`--speed-steps` long) in one process, interleaved
round by round so that they share whatever load the machine has. Memory: one step of each variant on the
full batch in its own child process, so that its peak RSS is its own. Variants:
- `batched-bf16` / `batched-fp32`: the policy's training forward (`policy.forward`): encoders and
  decoders on all B x T frames at once in cache-sized chunks with activation checkpointing, LSTM input
  projections precomputed, only the recurrence sequential; convs in bf16 autocast or fp32.
- `batched-bf16-no-checkpointing` (speed only): what the recomputation costs.
- `batched-fp32-state-feedback` (not in the default list): `batched-fp32` trained on its own predicted
  states (`state_feedback_weight=0.5`), whose LSTM input projections and next-state readout run step
  by step.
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

from lerobot_hdpl.policies.sarnn.core import NO_FAST_BF16, SIDES, cpu_runs_bf16, masked_mse, to_unit_range
from lerobot_hdpl.policies.sarnn.synthetic import make_policy, sequence_batch
from report import write_report  # benchmarks/report.py, beside this script


def _peak_rss_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def per_step_reference_loss(policy, batch) -> torch.Tensor:
    """The reference SARNN's training loop: the whole model called once per time step, fp32."""
    core = policy.model
    cfg = policy.config
    state = to_unit_range(batch["observation.state"])
    action = to_unit_range(batch["action"])
    images = {s: batch[f"observation.images.{s}"] for s in SIDES}
    noisy_state = state + torch.randn_like(state) * cfg.training_state_noise_std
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


def _train_step(policy, opt, batch, per_step: bool) -> float:
    start = time.perf_counter()
    loss = per_step_reference_loss(policy, batch) if per_step else policy.forward(batch)[0]
    loss.backward()
    opt.step()
    opt.zero_grad()
    return time.perf_counter() - start


def _make(variant: str, t: int):
    policy = make_policy(
        "hierarchical_sarnn",
        sequence_length=max(t, 2),
        train_bf16=variant.startswith("batched-bf16"),
        activation_checkpointing=not variant.endswith("-no-checkpointing"),
        state_feedback_weight=0.5 if variant.endswith("-state-feedback") else 0.0,
    )
    policy.train()
    return policy, torch.optim.Adam(policy.parameters(), lr=1e-3, eps=1e-7)


def _warm(policy, opt, per_step: bool) -> None:
    """Let oneDNN build its kernels on a small batch (not timed)."""
    warm = sequence_batch(b=2, t=4)
    for _ in range(2):
        _train_step(policy, opt, warm, per_step)


def child_memory(args) -> dict:
    """One training step of one variant on the full batch: peak RSS (and its time, for reference)."""
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    variant = args.child
    per_step = variant == "per-step-fp32"
    t = args.ref_steps if per_step else args.steps
    policy, opt = _make(variant, t)
    batch = sequence_batch(b=args.episodes, t=t)
    _warm(policy, opt, per_step)
    rss_before = _peak_rss_mb()
    seconds = _train_step(policy, opt, batch, per_step)
    return {
        "variant": variant,
        "episodes": args.episodes,
        "steps": t,
        "frames_per_batch": args.episodes * t,
        "seconds": seconds,
        "frames_per_s_single_run": args.episodes * t / seconds,
        "peak_rss_mb": _peak_rss_mb(),
        "peak_rss_mb_before_step": rss_before,
    }


def child_speed(args) -> dict:
    """All variants on the same batch, interleaved round by round so that they share the machine's load."""
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    variants = args.variants.split(",")
    t = args.speed_steps
    batch = sequence_batch(b=args.episodes, t=t)
    models = {}
    for v in variants:
        models[v] = _make(v, t)
        _warm(*models[v], v == "per-step-fp32")
    times = {v: [] for v in variants}
    for _ in range(args.rounds):
        for v in variants:
            times[v].append(_train_step(*models[v], batch, v == "per-step-fp32"))
    frames = args.episodes * t
    return {
        v: {"seconds_per_batch": ts, "frames_per_s": frames / min(ts), "episodes": args.episodes, "steps": t}
        for v, ts in times.items()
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
    p.add_argument("--steps", type=int, default=180, help="episode length of the memory runs")
    p.add_argument("--speed-steps", type=int, default=16, help="time steps of the interleaved speed runs")
    p.add_argument(
        "--ref-steps", type=int, default=12, help="time steps of the per-step reference memory run"
    )
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument(
        "--variants", default="batched-bf16,batched-fp32,per-step-fp32,batched-bf16-no-checkpointing"
    )
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "bench_policy_train.json"))
    p.add_argument("--child", default=None, help=argparse.SUPPRESS)
    args = p.parse_args()
    if args.child == "speed":
        print(json.dumps(child_speed(args)))
        return
    if args.child:
        print(json.dumps(child_memory(args)))
        return

    def run_child(name: str, env: dict | None = None) -> dict:
        keys = ("episodes", "steps", "speed_steps", "ref_steps", "rounds", "threads", "variants")
        cmd = [sys.executable, __file__, "--child", name] + [
            f"--{k.replace('_', '-')}={getattr(args, k)}" for k in keys
        ]
        child_env = dict(os.environ, **(env or {}))
        out = subprocess.run(cmd, capture_output=True, text=True, check=True, env=child_env).stdout
        return json.loads(out.strip().splitlines()[-1])

    if not cpu_runs_bf16():
        print(f"{NO_FAST_BF16}, the bf16 variants below included", flush=True)
    print(
        f"speed: {args.episodes} episodes x {args.speed_steps} steps, {args.rounds} interleaved rounds, "
        f"{args.threads} thread(s), load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs",
        flush=True,
    )
    speed = run_child("speed")
    for v, r in speed.items():
        print(
            f"  {v:14s} {r['frames_per_s']:8.1f} frames/s   (seconds per batch {['%.1f' % x for x in r['seconds_per_batch']]})"
        )
    summary = {}
    if "per-step-fp32" in speed:
        for v in ("batched-bf16", "batched-fp32"):
            if v in speed:
                summary[f"speedup_{v}_vs_per_step_fp32"] = (
                    speed[v]["frames_per_s"] / speed["per-step-fp32"]["frames_per_s"]
                )
                print(f"  speed-up {v} vs per-step fp32: {summary[f'speedup_{v}_vs_per_step_fp32']:.2f}x")

    print(
        f"memory: one training step on {args.episodes} x {args.steps} (per-step reference: x {args.ref_steps})",
        flush=True,
    )
    memory = {}
    for v in args.variants.split(","):
        if v.endswith("-no-checkpointing"):
            continue  # speed only: without checkpointing the full batch does not fit
        r = run_child(v)
        if v == "per-step-fp32":
            growth = (r["peak_rss_mb"] - r["peak_rss_mb_before_step"]) / r["frames_per_batch"]
            r["extrapolated_peak_rss_mb_at_full_length"] = (
                r["peak_rss_mb_before_step"] + growth * args.episodes * args.steps
            )
        memory[v] = r
        extra = r.get("extrapolated_peak_rss_mb_at_full_length")
        print(
            f"  {v:14s} {r['episodes']}x{r['steps']}: peak RSS {r['peak_rss_mb']:7.0f} MB, step {r['seconds']:.0f} s"
            + (f"  (~{extra:.0f} MB at {args.episodes}x{args.steps}, extrapolated)" if extra else ""),
            flush=True,
        )
    if "batched-bf16" in memory:
        # glibc keeps freed chunk buffers (up to 32 MB each) in its heap; a fixed mmap threshold returns them.
        malloc_env = {"MALLOC_MMAP_THRESHOLD_": "4194304", "MALLOC_TRIM_THRESHOLD_": "8388608"}
        r = run_child("batched-bf16", malloc_env)
        r["env"] = malloc_env
        memory["batched-bf16 with MALLOC_MMAP_THRESHOLD_=4MB"] = r
        print(
            f"  batched-bf16 with MALLOC_MMAP_THRESHOLD_=4194304: peak RSS {r['peak_rss_mb']:7.0f} MB, "
            f"step {r['seconds']:.0f} s",
            flush=True,
        )
    acc = bf16_accuracy(args.threads)
    print(
        f"bf16 (image codec) vs fp32: gradient cosine {acc['grad_cosine_bf16_vs_fp32']:.6f}; relative loss difference "
        + ", ".join(
            f"{k} {v:.1e}" for k, v in acc["relative_loss_difference"].items() if k != "point_loss_weight"
        )
    )
    write_report(args.out, args.threads,
                 {"speed": speed, "memory": memory, "summary": summary, "bf16_accuracy": acc})


if __name__ == "__main__":
    main()

"""`select_action` latency, batch 1, one thread, p50 / p99 over an episode; LeRobot ACT beside it.

    .venv/bin/python benchmarks/bench_policy_latency.py                 # 180-step episode, 1 thread

Measured on the TOMM shapes (two 64x64 images, state 10, action 6), untrained weights (latency
does not depend on the values):
- `hierarchical_sarnn` / `single_sarnn` `select_action` with `inference_bf16` on and off (policy only,
  and with LeRobot's pre/post processors around it), and the hierarchical one with the input filter split
  (touch and points filtered, motion measured: AIREC's best setting);
- the per-step reference: the same hierarchical model run the way the reference SARNN runs it at
  inference, both encoders, LSTMs, heads and the image decoder every step, fp32, NCHW;
- LeRobot ACT (resnet18, chunk 100, default config, no pretrained download) predicting one chunk;
- accuracy of bf16 inference: the largest difference of actions and attention points from fp32 over
  the episode, same weights and inputs.
Prints a table and writes JSON (default benchmarks/results/bench_policy_latency.json). Not a test.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import torch

from lerobot_hdpl.experiments.comparison import latency_summary
from lerobot_hdpl.policies.sarnn.core import NO_FAST_BF16, SIDES, cpu_runs_bf16, to_unit_range
from lerobot_hdpl.policies.sarnn.synthetic import make_policy, sequence_batch, step_batch
from report import write_report  # benchmarks/report.py, beside this script


def _percentiles(times_s: list[float]) -> dict:
    return latency_summary([t * 1e3 for t in times_s])


def _time_episode(fn, frames: list[dict], warmup: int) -> list[float]:
    for i in range(warmup):
        fn(frames[i % len(frames)])
    times = []
    for frame in frames:
        start = time.perf_counter()
        fn(frame)
        times.append(time.perf_counter() - start)
    return times


def reference_step(policy):
    """The reference SARNN's inference step: everything, image decoding included, fp32, NCHW."""
    core = policy.model
    state = {"rec": None}

    @torch.no_grad()
    def step(obs):
        if state["rec"] is None:
            state["rec"] = core.initial_state(1, torch.device("cpu"))
        pts, feats = {}, {}
        for s in SIDES:
            img = obs[f"observation.images.{s}"]
            pts[s], _ = core.vision[s].encode_points(img)
            feats[s] = core.vision[s].encode_features(img)
        sides = core._split_state(to_unit_range(obs["observation.state"]))
        x = {s: torch.cat([pts[s].flatten(-2), sides[s]], -1) for s in SIDES}
        h_l, h_r, state["rec"], _ = core.recurrent_step(
            core.project_inputs(x["left"], x["right"]), state["rec"]
        )
        outs = {"left": core.heads["left"](h_l), "right": core.heads["right"](h_r)}
        images = {s: core.vision[s].decode(feats[s], outs[s][2]) for s in SIDES}
        return core._merge_action(outs["left"][1], outs["right"][1]), images

    return step


def _act_policy():
    from lerobot.configs import FeatureType, PolicyFeature
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    img = PolicyFeature(FeatureType.VISUAL, (3, 64, 64))
    cfg = ACTConfig(
        input_features={
            "observation.images.left": img,
            "observation.images.right": img,
            "observation.state": PolicyFeature(FeatureType.STATE, (10,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (6,))},
        pretrained_backbone_weights=None,
        device="cpu",
    )
    policy = ACTPolicy(cfg)
    policy.eval()
    return policy


def _processors(policy):
    from lerobot.policies.factory import make_pre_post_processors

    stats = {
        "observation.state": {"min": torch.full((10,), -1.0), "max": torch.full((10,), 1.0)},
        "action": {"min": torch.full((6,), -1.0), "max": torch.full((6,), 1.0)},
    }
    return make_pre_post_processors(policy.config, dataset_stats=stats)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--steps", type=int, default=180, help="episode length (timed steps)")
    p.add_argument("--warmup", type=int, default=20)
    p.add_argument("--act-calls", type=int, default=30, help="ACT chunk predictions timed (0: skip ACT)")
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--out", default=str(Path(__file__).parent / "results" / "bench_policy_latency.json"))
    args = p.parse_args()
    if not cpu_runs_bf16():
        print(f"{NO_FAST_BF16}, the bf16 variants below included", flush=True)
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    seq = sequence_batch(b=1, t=args.steps, seed=5)
    frames = [step_batch(seq, t) for t in range(args.steps)]
    raw_frames = [{k: v[0] for k, v in f.items()} for f in frames]  # unbatched, as a robot/env gives them
    results = {}

    def record(name, times, note=""):
        results[name] = _percentiles(times) | ({"note": note} if note else {})
        r = results[name]
        print(f"{name:44s} p50 {r['p50_ms']:7.3f} ms   p99 {r['p99_ms']:7.3f} ms   {note}", flush=True)

    for kind in ("hierarchical_sarnn", "single_sarnn"):
        for bf16 in (True, False):
            policy = make_policy(kind, inference_bf16=bf16)
            policy.eval()
            policy.reset()
            name = f"{kind} select_action {'bf16' if bf16 else 'fp32'}"
            record(name, _time_episode(policy.select_action, frames, args.warmup))
            if kind == "hierarchical_sarnn" and bf16:
                pre, post = _processors(policy)
                policy.reset()
                record(
                    f"{kind} pre + select_action + post (bf16)",
                    _time_episode(lambda f: post(policy.select_action(pre(f))), raw_frames, args.warmup),
                )
                policy.reset()
                policy.config.predict_images_at_inference = True
                record(
                    f"{kind} select_action + images (bf16)",
                    _time_episode(policy.select_action, frames, args.warmup),
                )
                policy.config.predict_images_at_inference = False

    # The input filter mixes each input with the step before's prediction; AIREC's best setting
    # filters touch and points but not the joints, which splits each side's state in two.
    filtered = make_policy("hierarchical_sarnn", inference_bf16=False, measured_input_weight=0.15,
                           measured_motion_weight=1.0, measured_point_weight=0.5)
    filtered.eval()
    filtered.reset()
    record("hierarchical_sarnn select_action fp32, filter split", _time_episode(filtered.select_action, frames, args.warmup),
           "sensors 0.15, motion 1, points 0.5")

    ref_policy = make_policy("hierarchical_sarnn", inference_bf16=False)
    ref_policy.eval()
    record(
        "per-step reference (fp32, NCHW, image decoding)",
        _time_episode(reference_step(ref_policy), frames, args.warmup),
        "the reference SARNN's way of running",
    )

    if args.act_calls > 0:  # 0 skips ACT (its resnet18 chunk is the slow part of this benchmark)
        act = _act_policy()
        n_params = sum(q.numel() for q in act.parameters())
        with torch.no_grad():
            record(
                "LeRobot ACT predict_action_chunk",
                _time_episode(act.predict_action_chunk, frames[: args.act_calls], 3),
                f"{n_params / 1e6:.1f} M parameters, chunk {act.config.chunk_size}",
            )

    # bf16 inference accuracy against fp32, same weights and inputs.
    fp32 = make_policy("hierarchical_sarnn", inference_bf16=False)
    bf16 = make_policy("hierarchical_sarnn", inference_bf16=True)
    bf16.load_state_dict(fp32.state_dict())
    for pol in (fp32, bf16):
        pol.eval()
        pol.reset()
    d_action, d_points = 0.0, 0.0
    for f in frames:
        a32, a16 = fp32.select_action(f), bf16.select_action(f)
        d_action = max(d_action, (a32 - a16).abs().max().item())
        for s in SIDES:
            d_points = max(
                d_points, (fp32.last_step[f"{s}_points"] - bf16.last_step[f"{s}_points"]).abs().max().item()
            )
    accuracy = {"max_abs_action_diff_normalized": d_action, "max_abs_point_diff": d_points}
    print(
        f"bf16 vs fp32 inference over the episode: max |d action| {d_action:.2e} (of range 2), max |d point| {d_points:.2e} (of range 1)"
    )

    ours = results["hierarchical_sarnn select_action fp32"]["p50_ms"]
    ours_bf16 = results["hierarchical_sarnn select_action bf16"]["p50_ms"]
    ref = results["per-step reference (fp32, NCHW, image decoding)"]["p50_ms"]
    summary = {
        "speedup_fp32_vs_per_step_reference": ref / ours,
        "speedup_bf16_vs_per_step_reference": ref / ours_bf16,
    }
    line = (f"hierarchical_sarnn select_action is {ref / ours:.1f}x (fp32, default) / {ref / ours_bf16:.1f}x (bf16) "
            "faster than the per-step reference")
    if "LeRobot ACT predict_action_chunk" in results:
        act_p50 = results["LeRobot ACT predict_action_chunk"]["p50_ms"]
        summary["act_chunk_vs_ours_fp32"] = act_p50 / ours
        line += f"; one ACT chunk costs {act_p50 / ours:.0f}x one fp32 step"
    print(line)
    write_report(args.out, args.threads,
                 {"steps": args.steps, "results": results, "summary": summary, "bf16_accuracy": accuracy})


if __name__ == "__main__":
    main()

"""Dataset benchmarks: image storage (PNG-in-parquet vs video) and protocol generation time.

    python benchmarks/bench_collect.py storage [--episodes 24 --frames 180]
        Writes the same synthetic two-camera 64x64 dataset twice (use_videos=False: PNG
        images inside the parquet files; use_videos=True: AV1 mp4 per camera) and times writing
        and the two ways training reads it: single random frames (a shuffled DataLoader over
        frames, as lerobot-train with a feed-forward policy) and whole-episode windows (what
        the recurrent SARNN policies train on: all 180 frames of both cameras at once).

    python benchmarks/bench_collect.py read DIR [DIR ...]
        The same two read timings on datasets already written (e.g. one protocol collected
        twice, with `--storage png` and `--storage video`).

    python benchmarks/bench_collect.py generate --robot airec [--storage video|png] [--out DIR]
        Times `lerobot-hdpl collect` for the full protocol (AIREC: 48 x 151 frames; goal
        under 90 s on the 2-core development machine). Reports the load average, since the
        development machine is shared.

Measured on the 2-core development machine (shared with other jobs; load average in brackets):
    generate airec, video: 48 episodes, 7248 frames, 60.2 s wall, 68.9 CPU-s   [load 3.2 -> 2.9]
                           the same run on a busier machine: 135 s wall, 74.9 CPU-s [6.9 -> 8.8]
    generate tomm,  video: 24 episodes, 4320 frames, 40.3 s wall, 37.6 CPU-s   [2.8 -> 4.0]
    read, AIREC protocol (48 x 151): whole-episode window PNG 293 ms, video 119 ms;
                                     random frames PNG 1022/s, video 170/s
    storage, synthetic 24 x 180: window PNG 464 ms, video 139 ms; random PNG 848/s, video 194/s;
                                 write PNG 16.5 s, video 27.8 s
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def _synthetic_frames(n_frames: int, rng: np.random.Generator):
    """Smoothly moving blobs on a textured background: compresses like a rendered sim scene."""
    yy, xx = np.mgrid[0:64, 0:64]
    background = (rng.integers(0, 40, (64, 64, 3)) + np.array([90, 110, 120])).astype(np.float32)
    cx0, cy0 = rng.uniform(15, 50, 2)
    for t in range(n_frames):
        cx, cy = cx0 + 8 * np.sin(t / 20), cy0 + 6 * np.cos(t / 25)
        blob = np.exp(-((xx - cx) ** 2 + (yy - cy) ** 2) / 60.0)[..., None]
        image = background * (1 - blob) + blob * np.array([200, 150, 60])
        yield image.clip(0, 255).astype(np.uint8)


def _write(root: Path, use_videos: bool, episodes: int, frames: int) -> float:
    from lerobot.datasets import LeRobotDataset

    features = {
        "observation.images.left": {"dtype": "video" if use_videos else "image", "shape": (64, 64, 3), "names": ["height", "width", "channels"]},
        "observation.images.right": {"dtype": "video" if use_videos else "image", "shape": (64, 64, 3), "names": ["height", "width", "channels"]},
        "observation.state": {"dtype": "float32", "shape": (28,), "names": [f"s{i}" for i in range(28)]},
        "action": {"dtype": "float32", "shape": (12,), "names": [f"a{i}" for i in range(12)]},
    }
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    ds = LeRobotDataset.create("bench/storage", fps=10, features=features, root=root, robot_type="airec_sim", use_videos=use_videos)
    for _ in range(episodes):
        lefts, rights = _synthetic_frames(frames, rng), _synthetic_frames(frames, rng)
        for left, right in zip(lefts, rights, strict=True):
            ds.add_frame({
                "observation.images.left": left,
                "observation.images.right": right,
                "observation.state": rng.standard_normal(28).astype(np.float32),
                "action": rng.standard_normal(12).astype(np.float32),
                "task": "lift the box",
            })
        ds.save_episode()
    ds.finalize()
    return time.perf_counter() - start


def _read(root: Path, frames: int, n_random: int = 600, repo_id: str = "bench/storage") -> dict:
    import torch
    from lerobot.datasets import LeRobotDataset

    ds = LeRobotDataset(repo_id, root=root)
    order = np.random.default_rng(1).permutation(len(ds))[:n_random]
    ds[0]  # warm up (opens files, decoders)
    start = time.perf_counter()
    for i in order:
        ds[int(i)]
    random_fps = n_random / (time.perf_counter() - start)

    window = [i / 10 for i in range(frames)]
    dsw = LeRobotDataset(
        repo_id, root=root,
        delta_timestamps={"observation.images.left": window, "observation.images.right": window,
                          "observation.state": window, "action": window},
    )
    first = [int(dsw.meta.episodes["dataset_from_index"][e]) for e in range(dsw.meta.total_episodes)]
    dsw[first[0]]
    start = time.perf_counter()
    for idx in first[1:9]:
        item = dsw[idx]
    window_s = (time.perf_counter() - start) / 8
    assert item["observation.images.left"].shape == (frames, 3, 64, 64)
    size_mb = sum(p.stat().st_size for p in root.rglob("*") if p.is_file()) / 1e6
    torch.set_num_threads(torch.get_num_threads())
    return {"random_frames_per_s": round(random_fps, 1), "episode_window_ms": round(1000 * window_s, 1),
            "window_frames_per_s": round(frames / window_s, 1), "size_mb": round(size_mb, 2)}


def bench_storage(args) -> dict:
    results = {}
    base = Path(tempfile.mkdtemp(prefix="hdpl_storage_"))
    try:
        for label, use_videos in (("png_in_parquet", False), ("video", True)):
            root = base / label
            write_s = _write(root, use_videos, args.episodes, args.frames)
            results[label] = {"write_s": round(write_s, 1), **_read(root, args.frames)}
            print(label, results[label], flush=True)
    finally:
        shutil.rmtree(base, ignore_errors=True)
    return results


def bench_read(args) -> dict:
    """Read speed of existing datasets (e.g. the same protocol collected with --storage png / video)."""
    import json as _json

    results = {}
    for root in map(Path, args.roots):
        info = _json.loads((root / "meta" / "info.json").read_text())
        repo_id = _json.loads((root / "meta" / "hdpl_protocol.json").read_text())["repo_id"] \
            if (root / "meta" / "hdpl_protocol.json").exists() else "bench/read"
        frames = int(min(ep for ep in __import__("pandas").read_parquet(root / "meta" / "episodes")["length"]))
        results[str(root)] = {"video": bool(info.get("video_path")) and any(
            f.get("dtype") == "video" for f in info["features"].values()), **_read(root, frames, 300, repo_id)}
        print(root, results[str(root)], flush=True)
    return results


def bench_generate(args) -> dict:
    from lerobot_hdpl.datasets import collect

    out = Path(args.out or tempfile.mkdtemp(prefix="hdpl_collect_")) / args.robot
    if out.exists():
        shutil.rmtree(out)
    parser = argparse.ArgumentParser()
    collect.add_arguments(parser)
    cargs = parser.parse_args(["--robot", args.robot, "--root", str(out), "--seed", "0", "--no-progress",
                               "--storage", args.storage])
    load_before = os.getloadavg()[0]
    import resource

    def cpu_s() -> float:
        own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
        return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime

    start, cpu0 = time.perf_counter(), cpu_s()
    rc = collect.run(cargs)
    elapsed, cpu = time.perf_counter() - start, cpu_s() - cpu0
    from lerobot.datasets import LeRobotDataset

    ds = LeRobotDataset(cargs.repo_id or collect.default_repo_id(args.robot), root=out)
    result = {"robot": args.robot, "storage": args.storage, "rc": rc, "episodes": ds.num_episodes,
              "frames": ds.num_frames, "seconds": round(elapsed, 1),
              "frames_per_s": round(ds.num_frames / elapsed, 1), "cpu_seconds": round(cpu, 1),
              "load_average_before_after": [round(load_before, 2), round(os.getloadavg()[0], 2)],
              "cpus": os.cpu_count()}
    print(result, flush=True)
    return result


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="what", required=True)
    s = sub.add_parser("storage")
    s.add_argument("--episodes", type=int, default=24)
    s.add_argument("--frames", type=int, default=180)
    r = sub.add_parser("read")
    r.add_argument("roots", nargs="+", help="dataset folders")
    g = sub.add_parser("generate")
    g.add_argument("--robot", choices=["tomm", "airec"], default="airec")
    g.add_argument("--out", default=None)
    g.add_argument("--storage", choices=["video", "png"], default="video")
    parser.add_argument("--json", default=None, help="also write the results here")
    args = parser.parse_args(argv)
    result = {"storage": bench_storage, "read": bench_read, "generate": bench_generate}[args.what](args)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())

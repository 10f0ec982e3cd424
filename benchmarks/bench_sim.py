"""Simulation speed: control steps per second (10 Hz steps, both 64x64 images rendered), one process.

Goal (issue 2): >= 200 steps/s on the 2-core development machine, i.e. 20x real time.

    .venv/bin/python benchmarks/bench_sim.py [--robot tomm] [--episodes 3] [--json PATH]

Reports, per robot: full env steps/s following the scripted expert (contacts, squeeze, lift) and
under random actions, plus the per-step cost of the parts (physics, rendering, low-level command).
On a shared machine wall-clock rates fall with the load; steps per CPU-second of the process (all its
threads) is the figure that does not, and the load average is recorded with the results.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

import lerobot_hdpl  # noqa: F401  (headless GL choice, registration)
from lerobot_hdpl.envs import ENVS
from lerobot_hdpl.envs.box_lift import PHYSICS_STEPS_PER_TICK


def _expert_rate(env, episodes: int) -> tuple[float, float, int]:
    """(wall-clock steps/s, steps per CPU-second of this process, steps) following the expert."""
    steps, elapsed, cpu = 0, 0.0, 0.0
    for seed in range(episodes):
        env.reset(seed=seed)
        t, c = time.perf_counter(), time.process_time()
        while True:
            _, _, term, trunc, _ = env.step(env.expert_action())
            steps += 1
            if term or trunc:
                break
        elapsed += time.perf_counter() - t
        cpu += time.process_time() - c
    return steps / elapsed, steps / cpu, steps


def _random_rate(env, steps: int) -> float:
    rng = np.random.default_rng(0)
    low, high = env.action_space.low, env.action_space.high
    env.reset(seed=0)
    # Small random steps around the current command keep the episode alive (big jumps end it early).
    cmd = env._command.astype(np.float32)
    t = time.perf_counter()
    for _ in range(steps):
        cmd = np.clip(cmd + rng.normal(0, 0.01, cmd.shape).astype(np.float32), low, high)
        _, _, term, trunc, _ = env.step(cmd)
        if term or trunc:
            env.reset()
            cmd = env._command.astype(np.float32)
    return steps / (time.perf_counter() - t)


def _parts_ms(env, n: int = 200) -> dict:
    import mujoco

    env.reset(seed=0)
    for _ in range(50):
        env.step(env.expert_action())  # in the grasp: contacts active
    m, d = env.model, env.data
    snapshot = (d.qpos.copy(), d.qvel.copy(), d.ctrl.copy())
    t = time.perf_counter()
    for _ in range(n // 10):
        mujoco.mj_step(m, d, nstep=5 * PHYSICS_STEPS_PER_TICK)
    physics = (time.perf_counter() - t) / (n // 10) * 1e3
    d.qpos[:], d.qvel[:], d.ctrl[:] = snapshot
    mujoco.mj_forward(m, d)
    t = time.perf_counter()
    for _ in range(n):
        env._render_frame()
    render = (time.perf_counter() - t) / n * 1e3
    cmd = env._command.copy()
    t = time.perf_counter()
    for _ in range(n):
        for _ in range(5):
            env.robot.apply_command(d, cmd)
    command = (time.perf_counter() - t) / n * 1e3
    return {
        "physics_50_steps_ms": round(physics, 3),
        "render_64x128_ms": round(render, 3),
        "low_level_5_ticks_ms": round(command, 3),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", action="append", help="robot(s) to measure (default: all registered)")
    parser.add_argument("--episodes", type=int, default=3, help="expert episodes per robot")
    parser.add_argument("--random-steps", type=int, default=300)
    parser.add_argument("--json", type=Path, default=Path("benchmarks/results/bench_sim.json"))
    args = parser.parse_args(argv)

    results = {
        "machine": {"cpus": os.cpu_count(), "processor": platform.processor() or platform.machine(),
                    "mujoco_gl": os.environ.get("MUJOCO_GL", ""),
                    "load_average_1min_at_start": round(os.getloadavg()[0], 2)},
        "goal_steps_per_s": 200,
        "robots": {},
    }
    for name in args.robot or sorted(ENVS):
        env = ENVS[name]()
        expert_rate, expert_cpu_rate, steps = _expert_rate(env, args.episodes)
        random_rate = _random_rate(env, args.random_steps)
        parts = _parts_ms(env)
        env.close()
        results["robots"][name] = {
            "expert_steps_per_s": round(expert_rate, 1),
            "expert_steps": steps,
            "expert_steps_per_cpu_s": round(expert_cpu_rate, 1),
            "random_steps_per_s": round(random_rate, 1),
            "real_time_factor": round(expert_rate / 10.0, 1),
            **parts,
        }
        print(
            f"{name:6s} expert {expert_rate:7.1f} steps/s ({steps} steps, {expert_rate / 10:.0f}x real time; "
            f"{expert_cpu_rate:.1f} per CPU-second)  "
            f"random {random_rate:7.1f} steps/s  | per step: physics {parts['physics_50_steps_ms']:.2f} ms, "
            f"render {parts['render_64x128_ms']:.2f} ms, low level {parts['low_level_5_ticks_ms']:.2f} ms"
        )
    results["machine"]["load_average_1min_at_end"] = round(os.getloadavg()[0], 2)
    print(f"load average (1 min) {results['machine']['load_average_1min_at_start']} -> "
          f"{results['machine']['load_average_1min_at_end']} on {os.cpu_count()} CPUs (shared machines read low)")
    args.json.parent.mkdir(parents=True, exist_ok=True)
    args.json.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())

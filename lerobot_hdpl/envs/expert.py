"""Helpers for scripted demonstrators: keyframed trajectories with minimum-jerk timing.

A human teleoperator moves smoothly between a few key poses; we write each side's plan as
keyframes (control step, target vector) and fill the steps between with the minimum-jerk profile
10 s^3 - 15 s^4 + 6 s^5 (Flash & Hogan 1985), which starts and ends at rest.
"""

from __future__ import annotations

import numpy as np


def minimum_jerk(s: np.ndarray | float) -> np.ndarray | float:
    s = np.clip(s, 0.0, 1.0)
    return s**3 * (10.0 - 15.0 * s + 6.0 * s**2)


class KeyframeTrajectory:
    """Piecewise minimum-jerk trajectory through (step, value) keyframes; held after the last one.

    `linear_segments`: indices k of the segments (keyframe k to k + 1) crossed at a constant speed
    instead, such as a guarded move that stops where the hand meets a surface.
    """

    def __init__(self, steps: list[float], values: list[np.ndarray], linear_segments: tuple[int, ...] = ()):
        if len(steps) != len(values) or not steps:
            raise ValueError("need as many keyframe values as steps, at least one")
        if any(b < a for a, b in zip(steps, steps[1:], strict=False)):
            raise ValueError(f"keyframe steps must not decrease: {steps}")
        if any(not 0 <= k < len(steps) - 1 for k in linear_segments):
            raise ValueError(f"linear segments must be in 0..{len(steps) - 2}, got {linear_segments}")
        self.steps = np.asarray(steps, dtype=np.float64)
        self.values = np.stack([np.asarray(v, dtype=np.float64) for v in values])
        self.linear_segments = frozenset(linear_segments)

    def __call__(self, step: float) -> np.ndarray:
        if step <= self.steps[0]:
            return self.values[0].copy()
        if step >= self.steps[-1]:
            return self.values[-1].copy()
        k = int(np.searchsorted(self.steps, step, side="right")) - 1
        t0, t1 = self.steps[k], self.steps[k + 1]
        if t1 <= t0:
            return self.values[k + 1].copy()
        s = (step - t0) / (t1 - t0)
        alpha = s if k in self.linear_segments else minimum_jerk(s)
        return self.values[k] + (self.values[k + 1] - self.values[k]) * alpha

    @property
    def end_step(self) -> float:
        return float(self.steps[-1])


PLAN_PHASES = {"contact": 4, "lift": 5, "hold": 6, "put_down": 7, "release": 9, "retract": 10}
"""Where each phase of the box lift begins, as an index into the twelve keyframes both robots'
demonstrators plan per hand: home, start, via, pre-grasp, contact (squeezing), squeezed, lifted,
held, down, settled, released, home (with an env's `stay_after_release`: released again, `end_pose`)."""


EASED_GRIP_DEPTH_M = 0.003
"""With an env's `ease_grip`, how far inside the box face the hands relax to while the set-down box
settles, before they let go: about 1.5 N on TOMM's palm pad, against 7-12 N while it is held. The
env's `eased_grip_depth_m` (`collect --eased-grip-depth-mm`) sets another depth."""


def end_pose(released, home, stay_after_release: bool):
    """A hand's last keyframe, a position or an orientation: `home`, or with an env's
    `stay_after_release` the one it let go at, so that the plan is the same up to the release."""
    return released if stay_after_release else home


def plan_phase_steps(trajectory: KeyframeTrajectory) -> dict[str, float]:
    """The control step each of `PLAN_PHASES` begins at in a demonstrator's keyframe plan."""
    if len(trajectory.steps) != 12:
        raise ValueError(f"expected the box lift's 12 keyframes, got {len(trajectory.steps)}")
    return {phase: float(trajectory.steps[k]) for phase, k in PLAN_PHASES.items()}


COMMAND_NOISE_CORRELATION_STEPS = 10.0
"""Correlation time of `CommandNoise`, in control steps (1 s at the sims' 10 Hz)."""


def check_command_noise_std(std: float) -> None:
    """Refuse a `CommandNoise` std that is not a finite number >= 0 (NaN included)."""
    if not (np.isfinite(std) and std >= 0):
        raise ValueError(f"command noise std must be a finite number >= 0, got {std}")


class CommandNoise:
    """Slowly wandering offsets added to the commands a demonstrator *sends*, not to those recorded.

    DART (Laskey et al. 2017, "DART: Noise Injection for Robust Imitation Learning"): a cloned
    policy drifts off the demonstrations in closed loop, into states no demonstration shows and so
    none teaches it to leave. Executing the demonstrator's commands with noise while recording its
    clean ones shows such states together with the command that leads back. The noise here is an
    Ornstein-Uhlenbeck process per action dimension (stationary std `std`, correlation time
    `correlation_steps` control steps), starting at zero: a learned policy's error wanders over a
    second or so rather than jittering step to step, and independent noise of the same std would
    mostly be smoothed away by the servos.
    """

    def __init__(self, std: float, size: int, rng: np.random.Generator,
                 correlation_steps: float = COMMAND_NOISE_CORRELATION_STEPS):
        check_command_noise_std(std)
        if not np.isfinite(correlation_steps) or correlation_steps <= 0:
            raise ValueError(f"command noise correlation time must be > 0 steps, got {correlation_steps}")
        self.std = float(std)
        self.decay = float(np.exp(-1.0 / correlation_steps))
        self.rng = rng
        self.offset = np.zeros(size)

    @classmethod
    def for_episode(cls, std: float, size: int, seed: int) -> CommandNoise | None:
        """The noise of the episode reset with `seed` (None for std 0): `collect` and the rollout
        helper draw the same, so the demonstrator can be rerun on a recorded episode's noise."""
        check_command_noise_std(std)  # before the std > 0 test, which NaN would pass as "no noise"
        return cls(std, size, np.random.default_rng([seed, 1])) if std > 0 else None

    def __call__(self, command: np.ndarray) -> np.ndarray:
        """`command` plus the current offset; then the offset takes one step."""
        noisy = np.asarray(command, dtype=np.float64) + self.offset
        kick = self.rng.normal(0.0, self.std * np.sqrt(1.0 - self.decay**2), self.offset.shape)
        self.offset = self.decay * self.offset + kick
        return noisy.astype(np.asarray(command).dtype)

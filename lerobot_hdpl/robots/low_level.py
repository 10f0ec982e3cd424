"""The real robots' low-level loop: Eq. 3 interpolation at 50 Hz, limit clamping, force stop.

The policy (or a teaching device) gives a new target every 0.1 s (10 Hz). Between two targets
the controller sends commands at 50 Hz along the straight line of Eq. 3
(`lerobot_hdpl.control.interpolate_command`), after clamping each target to the robot's
workspace (TOMM hand positions, metres) or joint limits (AIREC, radians). When a hand force
exceeds `force_limit_n` the controller stops sending and refuses every later target until
`clear_force_stop()` is called with the force back under the limit: the paper's "force error"
outcome on the real robot must end in a stop, not in a squeezed box or arm.

The controller never talks to hardware itself; it drives a `Transport` (the ROS 2 bridge in
`ros2_bridge.py`, or a fake in the tests), so all of this is tested without a robot.
"""

from __future__ import annotations

import logging
import threading
import time
from collections.abc import Callable
from typing import Protocol

import numpy as np

from lerobot_hdpl.control import (
    LOW_LEVEL_RATE_HZ,
    POLICY_PERIOD_S,
    interpolate_command,
    interpolation_waypoints,
)

logger = logging.getLogger(__name__)


class Transport(Protocol):
    """What the low-level loop needs from a robot connection."""

    def send_command(self, q: np.ndarray) -> None:
        """Send one low-level command (hand positions or joint angles, action order)."""

    def read_hand_forces(self) -> np.ndarray:
        """The latest force per hand, newtons, (2,) left then right."""


class ForceLimitExceeded(RuntimeError):
    """A hand force went over `force_limit_n`; the controller has stopped sending commands."""


class InterpolatingController:
    """Clamp each 10 Hz target, interpolate to it at 50 Hz (Eq. 3), stop on excessive force.

    Use either `start()` (a background thread calls `tick()` at `rate_hz`; `set_target()`
    returns at once, the way LeRobot's 10 Hz loops expect `send_action` to) or `execute()`
    (blocks for one policy period sending the Eq. 3 waypoints; no thread).

    Args:
        transport: where commands go and hand forces come from.
        lower, upper: per-dimension limits every target is clamped to.
        force_limit_n: a hand force above this stops the controller.
        rate_hz, period_s: low-level rate and policy period (Eq. 3: 50 Hz, 0.1 s).
        clock, sleep: injectable for tests (default `time.monotonic`, `time.sleep`).
    """

    def __init__(
        self,
        transport: Transport,
        lower,
        upper,
        force_limit_n: float,
        rate_hz: int = LOW_LEVEL_RATE_HZ,
        period_s: float = POLICY_PERIOD_S,
        clock: Callable[[], float] = time.monotonic,
        sleep: Callable[[float], None] = time.sleep,
    ):
        self.transport = transport
        self.lower = np.asarray(lower, dtype=np.float64)
        self.upper = np.asarray(upper, dtype=np.float64)
        if self.lower.shape != self.upper.shape or np.any(self.lower > self.upper):
            raise ValueError(f"limits must have one shape and lower <= upper, got {lower} / {upper}")
        if force_limit_n <= 0:
            raise ValueError(f"force_limit_n must be positive, got {force_limit_n}")
        self.force_limit_n = float(force_limit_n)
        self.rate_hz = int(rate_hz)
        self.period_s = float(period_s)
        self.clock = clock
        self.sleep = sleep
        self.force_stopped = False
        self.stop_reason = ""
        self.last_sent: np.ndarray | None = None
        self.clamped_count = 0
        self._q0: np.ndarray | None = None
        self._q1: np.ndarray | None = None
        self._t0 = 0.0
        self._lock = threading.Lock()
        self._thread: threading.Thread | None = None
        self._running = threading.Event()

    # -- targets -------------------------------------------------------------------------
    def clamp(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=np.float64)
        if q.shape != self.lower.shape:
            raise ValueError(f"command has shape {q.shape}, the limits have {self.lower.shape}")
        if not np.all(np.isfinite(q)):
            raise ValueError(f"command contains non-finite values: {q}")
        clamped = np.clip(q, self.lower, self.upper)
        if np.any(clamped != q):
            self.clamped_count += 1
            logger.warning("command clamped to the limits: %s -> %s", q, clamped)
        return clamped

    def initialize(self, q_current) -> None:
        """Hold the robot's present command (its measured position) before the first target."""
        q = self.clamp(q_current)
        with self._lock:
            self._q0 = q.copy()
            self._q1 = q.copy()
            self._t0 = self.clock()

    def current_command(self, now: float | None = None) -> np.ndarray:
        """Eq. 3 evaluated at `now` between the previous and the latest target."""
        if self._q1 is None:
            raise RuntimeError("controller not initialized: call initialize(q_current) first")
        now = self.clock() if now is None else now
        return interpolate_command(self._q0, self._q1, now - self._t0, self.period_s)

    def set_target(self, q, now: float | None = None) -> np.ndarray:
        """Accept a new 10 Hz target; returns the clamped target that will be reached.

        Raises ForceLimitExceeded when the controller has stopped for excessive force.
        """
        self._check_forces()
        if self.force_stopped:
            raise ForceLimitExceeded(self.stop_reason)
        target = self.clamp(q)
        now = self.clock() if now is None else now
        with self._lock:
            # q0 is where the low-level command is now (the previous target once a full period
            # has passed), so a target arriving early never makes the command jump.
            self._q0 = self.current_command(now)
            self._q1 = target
            self._t0 = now
        return target.copy()

    # -- the 50 Hz loop ------------------------------------------------------------------
    def _check_forces(self) -> bool:
        forces = np.asarray(self.transport.read_hand_forces(), dtype=np.float64)
        if not self.force_stopped and np.any(forces > self.force_limit_n):
            self.force_stopped = True
            side = ["left", "right"][int(np.argmax(forces))] if forces.size == 2 else "a"
            self.stop_reason = (
                f"{side} hand force {forces.max():.1f} N exceeded force_limit_n={self.force_limit_n:.1f} N; "
                "the controller stopped sending commands. Free the hands, then call clear_force_stop()."
            )
            logger.error(self.stop_reason)
        return self.force_stopped

    def tick(self, now: float | None = None) -> np.ndarray | None:
        """Send one low-level command (Eq. 3 at `now`); None, and nothing sent, once force-stopped."""
        if self._check_forces():
            return None
        with self._lock:
            q = self.current_command(now)
        self.transport.send_command(q)
        self.last_sent = q
        return q

    def execute(self, q) -> np.ndarray:
        """Synchronous mode: set the target and send the Eq. 3 waypoints of one period, blocking."""
        start_cmd = self.current_command() if self._q1 is not None else None
        target = self.set_target(q)
        q0 = target if start_cmd is None else start_cmd
        dt = 1.0 / self.rate_hz
        for waypoint in interpolation_waypoints(q0, target, self.rate_hz, self.period_s):
            if self._check_forces():
                raise ForceLimitExceeded(self.stop_reason)
            self.transport.send_command(waypoint)
            self.last_sent = waypoint
            self.sleep(dt)
        with self._lock:  # the period is over: hold the target
            self._q0 = target.copy()
            self._q1 = target.copy()
            self._t0 = self.clock() - self.period_s
        return target

    def clear_force_stop(self) -> None:
        """Re-arm after a force stop; refused while a hand force is still over the limit."""
        forces = np.asarray(self.transport.read_hand_forces(), dtype=np.float64)
        if np.any(forces > self.force_limit_n):
            raise ForceLimitExceeded(f"hand forces {forces} N are still over {self.force_limit_n} N")
        self.force_stopped = False
        self.stop_reason = ""
        if self.last_sent is not None:  # hold where the stop left the robot
            self.initialize(self.last_sent)

    # -- background thread ---------------------------------------------------------------
    def start(self) -> None:
        if self._thread is not None:
            return
        self._running.set()
        self._thread = threading.Thread(target=self._loop, name="hdpl-low-level-50hz", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        dt = 1.0 / self.rate_hz
        next_t = self.clock()
        while self._running.is_set():
            try:
                self.tick()
            except Exception:  # a transport hiccup must not kill the loop silently
                logger.exception("low-level tick failed")
            next_t += dt
            self.sleep(max(0.0, next_t - self.clock()))

    def stop(self) -> None:
        self._running.clear()
        if self._thread is not None:
            self._thread.join(timeout=1.0)
            self._thread = None

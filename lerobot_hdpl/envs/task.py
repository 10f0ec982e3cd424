"""The box-lifting task's outcome, with the paper's meanings (Tables I and II).

- success: grasped with both hands, lifted, and put back near where it started (judged at the end).
- force_error (TOMM): a hand force exceeded the robot's limit, so the low-level controller stopped;
  the episode ends at once.
- fall (AIREC): grasped with both hands, then dropped; the episode ends at once. A robot without a
  `fall` class (TOMM) reports a drop as `fail`, which is how the paper counts a lost grasp there.
- fail: everything else, chiefly never grasping with both hands.
If the physics ever goes unstable (non-finite or runaway state, MuJoCo's bad-state warnings), the
episode ends at once with outcome `fail` and `info["unstable"] = True`.
"""

from __future__ import annotations

import numpy as np

GRASP_FORCE_MIN_N = 0.5
"""Normal force on the box from one hand above which that hand counts as holding it."""
LIFT_MIN_M = 0.03
"""The box counts as lifted once it is this far above its start height while held by both hands."""
PUT_BACK_TOLERANCE_M = 0.05
"""Largest horizontal distance from the start for `put back near start`."""
PUT_BACK_HEIGHT_TOLERANCE_M = 0.015
"""The box must rest within this of its start height at the end (i.e. be back on the table)."""
PUT_BACK_TILT_DEG = 15.0
"""Largest tilt of the box's vertical axis at the end."""
DROP_SPEED_M_S = 0.3
"""A box falling faster than this, above the table and not held by both hands, has been dropped."""
DROP_CLEARANCE_M = 0.01
"""Height of the box bottom above its rest height below which a fast descent is not a drop."""
DROP_STEP_M = 0.01
"""A box not held by both hands that came down more than this since the last control step, from
higher than PUT_BACK_HEIGHT_TOLERANCE_M, has been dropped: a box let go 3-5 cm up lands within one
0.1 s step, so its fall speed is never sampled, and it would otherwise count as put back. One let
go no higher than it may rest at the end has been put back."""
OFF_TABLE_M = 0.05
"""A box more than this below its start height has left the table."""
RUNAWAY_SPEED = 1.0e3
"""Any generalized velocity above this (m/s or rad/s) means the physics has gone unstable."""

RUNNING = "running"


class EpisodeMonitor:
    """Tracks one episode's grasp / lift / drop events and decides its outcome."""

    def __init__(self, outcome_names: tuple[str, ...], box_start_pos: np.ndarray):
        self.outcome_names = outcome_names
        self.box_start_pos = np.array(box_start_pos, dtype=np.float64)
        self.both_grasped = False
        self.hands_reached = [False, False]  # each hand touched the box at some step (not necessarily together)
        self.lifted = False
        self.max_lift_m = 0.0
        self.max_force_n = 0.0
        self.outcome = RUNNING
        self.end_reason = ""
        self.unstable = False
        self._last_rise = 0.0  # the box's height above its start at the last control step

    def _end(self, outcome: str, reason: str) -> None:
        if self.outcome == RUNNING:
            self.outcome = outcome
            self.end_reason = reason

    @property
    def both_reached(self) -> bool:
        """Both hands reached the box (Table I's "reaching motion completed"), together or not."""
        return all(self.hands_reached)

    @property
    def done(self) -> bool:
        return self.outcome != RUNNING

    def force_exceeded(self, forces: np.ndarray, limit: float | None) -> bool:
        """50 Hz check of the hand forces; ends the episode with force_error above the limit."""
        peak = float(np.max(forces))
        self.max_force_n = max(self.max_force_n, peak)
        if limit is not None and peak > limit and "force_error" in self.outcome_names:
            self._end("force_error", f"hand force {peak:.1f} N exceeded the limit {limit:.1f} N")
            return True
        return False

    def mark_unstable(self, reason: str) -> None:
        self.unstable = True
        self._end("fail", f"physics unstable: {reason}")

    def update(self, box_pos: np.ndarray, box_vel: np.ndarray, hold_forces: np.ndarray) -> None:
        """Once per control step: box position, linear velocity, normal force from each hand."""
        left, right = (float(f) >= GRASP_FORCE_MIN_N for f in hold_forces)
        both = left and right
        self.hands_reached = [self.hands_reached[0] or left, self.hands_reached[1] or right]
        rise = float(box_pos[2] - self.box_start_pos[2])
        if both:
            self.both_grasped = True
            self.max_lift_m = max(self.max_lift_m, rise)
            if rise >= LIFT_MIN_M:
                self.lifted = True
        if rise < -OFF_TABLE_M:
            self._end("fall" if self.both_grasped and "fall" in self.outcome_names else "fail", "box left the table")
            return
        falling = rise > DROP_CLEARANCE_M and float(box_vel[2]) < -DROP_SPEED_M_S
        # checked at 10 Hz: the whole fall from a low let-go fits between two checks
        landed = self._last_rise > PUT_BACK_HEIGHT_TOLERANCE_M and self._last_rise - rise > DROP_STEP_M
        # the higher of the last two: a box that landed between two checks is already back at rest
        let_go_m = max(self._last_rise, rise)
        self._last_rise = rise
        dropped = self.both_grasped and not both and (falling or landed)
        if dropped:
            self._end("fall" if "fall" in self.outcome_names else "fail",
                      f"box dropped after a two-hand grasp, from {100 * let_go_m:.1f} cm up")

    def offset_m(self, box_pos: np.ndarray) -> float:
        """The box's horizontal distance from its start (m), the distance the put-back check judges."""
        return float(np.linalg.norm(np.asarray(box_pos)[:2] - self.box_start_pos[:2]))

    def finish(self, box_pos: np.ndarray, box_up_z: float) -> str:
        """At the last step: success if lifted and put back near the start, else fail."""
        if self.done:
            return self.outcome
        horizontal = self.offset_m(box_pos)
        height = abs(float(box_pos[2] - self.box_start_pos[2]))
        tilt = float(np.degrees(np.arccos(np.clip(box_up_z, -1.0, 1.0))))
        if not self.both_grasped:
            self._end("fail", "never grasped with both hands")
        elif not self.lifted:
            self._end("fail", f"grasped but not lifted {LIFT_MIN_M * 100:.0f} cm")
        elif horizontal > PUT_BACK_TOLERANCE_M or height > PUT_BACK_HEIGHT_TOLERANCE_M or tilt > PUT_BACK_TILT_DEG:
            self._end(
                "fail",
                f"not put back near the start (off by {horizontal * 100:.1f} cm, height {height * 100:.1f} cm, "
                f"tilt {tilt:.0f} deg)",
            )
        else:
            self._end("success", "lifted and put back")
        return self.outcome

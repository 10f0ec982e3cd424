"""A sideways push on the held box: does the controller bring it back?

The scripted demonstrator commands joint targets fixed in the world: push the box while both hands
hold it, and the arms' servos pull it back to where the targets put it. A learned policy that
instead commanded "a little past where my joints are now" would re-base on the pushed pose and
keep the offset, and with it every small sideways slip, putting the box down off target. The push
tells the two apart.

Both robots squeeze the box along the world y axis, so the push is along y. It starts a few steps
after the box first counts as lifted (`envs.task.LIFT_MIN_M` up, held by both hands) and lasts a
fraction of a second; an episode that never lifts is never pushed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


PUSH_FORCE_N = {"airec": 40.0, "tomm": 10.0}
"""Per robot, a push that moves the demonstrator's held box 1-1.7 cm, and on TOMM stays well below
the 30 N hand force limit (a 40 N push there stops the low-level controller)."""


@dataclass
class SidePush:
    """Call once per control step, before the step's command is sent, with the unwrapped env."""

    force_n: float
    """Push along world +y, newtons (`PUSH_FORCE_N` for each robot)."""
    start_after_lift: int = 3
    """Control steps from the first lifted step to the push."""
    steps: int = 4
    """Control steps the push lasts (0.4 s at the policies' 10 Hz)."""
    lift_step: int | None = None
    """The step at which the box first counted as lifted (None: not yet, or never)."""
    offsets_m: list[float] = field(default_factory=list)
    """The box's sideways (y) offset from its start at each step, before that step's command."""

    def __call__(self, env) -> None:
        step = len(self.offsets_m)
        self.offsets_m.append(float(env.box_pos[1] - env.box_start_pos[1]))
        if self.lift_step is None and env.lifted:
            self.lift_step = step
        env.push_box((0.0, self.force_n if self.pushing(step) else 0.0, 0.0))

    def pushing(self, step: int) -> bool:
        """Whether the push is on during control step `step`."""
        if self.lift_step is None:
            return False
        return 0 <= step - self.lift_step - self.start_after_lift < self.steps

    @property
    def push_end(self) -> int | None:
        """The first step after the push (None: never pushed)."""
        return None if self.lift_step is None else self.lift_step + self.start_after_lift + self.steps

    def displacement(self, steps_after: int = 10) -> tuple[float, float | None] | None:
        """(how far the push moved the box, how much of that is left `steps_after` control steps
        later: None if the episode ended first), metres along y; None if it was never pushed."""
        end = self.push_end
        if end is None or end >= len(self.offsets_m):
            return None
        before = self.offsets_m[end - self.steps]
        later = end + steps_after
        left = self.offsets_m[later] - before if later < len(self.offsets_m) else None
        return self.offsets_m[end] - before, left

    def summary(self, steps_after: int = 10) -> str:
        """One line for a figure: the push's displacement and what is left of it later."""
        if self.lift_step is None:
            return "never lifted: not pushed"
        shift = self.displacement(steps_after)
        if shift is None:
            return "the episode ended during the push"
        moved, left = shift
        later = "the episode ended" if left is None else f"{100 * left:+.1f} cm left {steps_after} steps later"
        return f"pushed {100 * moved:+.1f} cm, {later}"

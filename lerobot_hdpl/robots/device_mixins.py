"""LeRobot's required device hooks for robots and teleoperators that have nothing behind them.

LeRobot's `Robot` and `Teleoperator` declare calibration, configuration and feedback as abstract
methods. None of ours has anything to do there: the sims need no calibration, the real arms'
own controllers are calibrated and hold the limits, and no teleoperator takes feedback. The
mixins go before LeRobot's base class so that their methods fill the abstract ones:
`class TommSim(NoCalibrationMixin, Robot)`.
"""

from __future__ import annotations


class NoCalibrationMixin:
    """Always calibrated; `calibrate` and `configure` do nothing."""

    @property
    def is_calibrated(self) -> bool:
        return True

    def calibrate(self) -> None:
        """Nothing to calibrate (sims; real arms whose controllers are calibrated; config offsets)."""

    def configure(self) -> None:
        """Nothing to write to the device (limits and the force stop live in the low-level controller)."""


class NoFeedbackMixin:
    """A teleoperator that takes no feedback."""

    @property
    def feedback_features(self) -> dict:
        return {}

    def send_feedback(self, feedback: dict) -> None:
        """The device takes no feedback."""

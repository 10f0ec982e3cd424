"""LeRobot's required device hooks for robots and teleoperators that have nothing behind them.

LeRobot's `Robot` and `Teleoperator` declare calibration, configuration and feedback as abstract
methods. None of ours has anything to do there: the sims need no calibration, the real arms'
own controllers are calibrated and hold the limits, and no teleoperator takes feedback. The
mixins go before LeRobot's base class so that their methods fill the abstract ones:
`class TommSim(NoCalibrationMixin, Robot)`.
"""

from __future__ import annotations

from functools import cached_property

from lerobot_hdpl.robots import names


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


class BimanualFeaturesMixin:
    """The named state and action features of a robot `family` (tomm / airec), sim or real alike.

    `_init_features(config)` in `__init__`: `config.feature_suffix` (if any) is appended to every
    name (`.pos` for `lerobot-rollout`, `names.ROLLOUT_SUFFIX`).
    """

    family: str = ""

    def _init_features(self, config) -> None:
        self.state_names, self.action_names = names.ROBOT_NAMES[self.family]
        self.feature_suffix = getattr(config, "feature_suffix", "")
        self.state_keys = [n + self.feature_suffix for n in self.state_names]
        self.action_keys = [n + self.feature_suffix for n in self.action_names]

    @cached_property
    def observation_features(self) -> dict:
        return names.observation_features(self.family, self.feature_suffix)

    @cached_property
    def action_features(self) -> dict:
        return names.action_features(self.family, self.feature_suffix)

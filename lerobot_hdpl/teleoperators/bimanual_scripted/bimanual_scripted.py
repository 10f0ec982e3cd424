"""`bimanual_scripted`: the sims' scripted demonstrator behind LeRobot's Teleoperator API.

`lerobot-record --robot.type=tomm_sim --teleop.type=bimanual_scripted` builds the robot and
this teleoperator separately (and connects the teleoperator first), so the robot is looked up
in `lerobot_hdpl.robots.sim_registry` on the first `get_action()`, by `robot_id`.
"""

from __future__ import annotations

from lerobot.teleoperators import Teleoperator
from lerobot.utils.decorators import check_if_already_connected, check_if_not_connected

from lerobot_hdpl.robots import names, sim_registry
from lerobot_hdpl.robots.device_mixins import NoCalibrationMixin, NoFeedbackMixin
from lerobot_hdpl.teleoperators.bimanual_scripted.config_bimanual_scripted import BimanualScriptedConfig


class BimanualScripted(NoCalibrationMixin, NoFeedbackMixin, Teleoperator):
    config_class = BimanualScriptedConfig
    name = "bimanual_scripted"

    def __init__(self, config: BimanualScriptedConfig):
        super().__init__(config)
        self.config = config
        self._connected = False
        self.robot = None

    @property
    def action_features(self) -> dict:
        if self.robot is not None:
            return dict(self.robot.action_features)
        return names.action_features(self.config.family) if self.config.family else {}

    @property
    def is_connected(self) -> bool:
        return self._connected

    @check_if_already_connected
    def connect(self, calibrate: bool = True) -> None:
        self._connected = True

    def _robot(self):
        if self.robot is None or not self.robot.is_connected:
            self.robot = sim_registry.lookup(self.config.robot_id)
            if self.config.family and self.robot.family != self.config.family:
                raise ValueError(f"teleop family {self.config.family!r} but robot {self.robot.name!r}")
        return self.robot

    @check_if_not_connected
    def get_action(self) -> dict:
        return self._robot().expert_action()

    @check_if_not_connected
    def disconnect(self) -> None:
        self._connected = False
        self.robot = None

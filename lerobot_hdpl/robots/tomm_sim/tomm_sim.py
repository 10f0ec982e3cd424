"""`tomm_sim`: the TOMM box-lifting sim as a LeRobot Robot."""

from lerobot_hdpl.robots.sim import SimBimanualRobot
from lerobot_hdpl.robots.tomm_sim.config_tomm_sim import TommSimConfig


class TommSim(SimBimanualRobot):
    config_class = TommSimConfig
    name = "tomm_sim"
    family = "tomm"
    gym_id = "lerobot_hdpl/TommBoxLift-v0"

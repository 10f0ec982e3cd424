"""`airec_sim`: the AIREC box-lifting sim as a LeRobot Robot."""

from lerobot_hdpl.robots.sim import SimBimanualRobot
from lerobot_hdpl.robots.airec_sim.config_airec_sim import AirecSimConfig


class AirecSim(SimBimanualRobot):
    config_class = AirecSimConfig
    name = "airec_sim"
    family = "airec"
    gym_id = "lerobot_hdpl/AirecBoxLift-v0"

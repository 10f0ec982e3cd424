from lerobot_hdpl.robots.tomm_sim.config_tomm_sim import TommSimConfig
from lerobot_hdpl.robots.tomm_sim.tomm_sim import TommSim

__all__ = ["TommSim", "TommSimConfig"]

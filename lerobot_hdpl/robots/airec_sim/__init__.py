from lerobot_hdpl.robots.airec_sim.config_airec_sim import AirecSimConfig
from lerobot_hdpl.robots.airec_sim.airec_sim import AirecSim

__all__ = ["AirecSim", "AirecSimConfig"]

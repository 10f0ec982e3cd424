from lerobot_hdpl.robots.tomm.config_tomm import TommConfig
from lerobot_hdpl.robots.tomm.tomm import Tomm

__all__ = ["Tomm", "TommConfig"]

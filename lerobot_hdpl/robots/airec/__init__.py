from lerobot_hdpl.robots.airec.airec import Airec
from lerobot_hdpl.robots.airec.config_airec import AirecConfig

__all__ = ["Airec", "AirecConfig"]

from lerobot_hdpl.teleoperators.vive.config_vive import ViveConfig
from lerobot_hdpl.teleoperators.vive.vive import Vive, clutched_hand_target

__all__ = ["Vive", "ViveConfig", "clutched_hand_target"]

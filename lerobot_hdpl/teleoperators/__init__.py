"""LeRobot teleoperators: `bimanual_scripted` and `bimanual_keyboard` for the sims, `vive`
(TOMM's HTC Vive controllers) and `lead_through` (AIREC's lead-through device) for the real
robots. Importing this package registers the configs; device libraries (pynput, openvr,
rclpy) are imported only on `connect()`.
"""

from lerobot_hdpl.teleoperators.bimanual_keyboard.config_bimanual_keyboard import BimanualKeyboardConfig
from lerobot_hdpl.teleoperators.bimanual_scripted.config_bimanual_scripted import BimanualScriptedConfig
from lerobot_hdpl.teleoperators.lead_through.config_lead_through import LeadThroughConfig
from lerobot_hdpl.teleoperators.vive.config_vive import ViveConfig

__all__ = ["BimanualKeyboardConfig", "BimanualScriptedConfig", "LeadThroughConfig", "ViveConfig"]

from lerobot_hdpl.teleoperators.bimanual_keyboard.bimanual_keyboard import BimanualKeyboard, apply_keys
from lerobot_hdpl.teleoperators.bimanual_keyboard.config_bimanual_keyboard import BimanualKeyboardConfig

__all__ = ["BimanualKeyboard", "BimanualKeyboardConfig", "apply_keys"]

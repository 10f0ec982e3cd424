from lerobot_hdpl.teleoperators.bimanual_scripted.bimanual_scripted import BimanualScripted
from lerobot_hdpl.teleoperators.bimanual_scripted.config_bimanual_scripted import BimanualScriptedConfig

__all__ = ["BimanualScripted", "BimanualScriptedConfig"]

"""LeRobot robots: `tomm_sim`, `airec_sim` (the MuJoCo sims), `tomm`, `airec` (real, via ROS 2).

Importing this package registers the four configs with `RobotConfig`; LeRobot's
`make_robot_from_config` then finds each robot class next to its config by name
(`TommSimConfig` -> `TommSim` in the same package). Nothing heavy is imported here: the sims
are built on `connect()`, ROS 2 is imported when a real robot connects.
"""

from lerobot_hdpl.robots.airec.config_airec import AirecConfig
from lerobot_hdpl.robots.airec_sim.config_airec_sim import AirecSimConfig
from lerobot_hdpl.robots.tomm.config_tomm import TommConfig
from lerobot_hdpl.robots.tomm_sim.config_tomm_sim import TommSimConfig

__all__ = ["AirecConfig", "AirecSimConfig", "TommConfig", "TommSimConfig"]

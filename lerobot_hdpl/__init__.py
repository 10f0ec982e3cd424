"""lerobot-hdpl: Hierarchical Deep Predictive Learning for bimanual robots, as a LeRobot plugin.

Importing this package registers, in LeRobot's registries:
- policies `hierarchical_sarnn` and `single_sarnn` (`lerobot_hdpl.policies`),
- env types `tomm` and `airec` and their Gymnasium ids (`lerobot_hdpl.envs`),
- robots `tomm_sim`, `airec_sim`, `tomm`, `airec` (`lerobot_hdpl.robots`),
- teleoperators (`lerobot_hdpl.teleoperators`).
"""

from lerobot_hdpl._headless import choose_mujoco_gl

choose_mujoco_gl()

from lerobot_hdpl import envs, policies, robots, teleoperators  # noqa: E402,F401

__version__ = "0.1.0"

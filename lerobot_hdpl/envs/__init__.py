"""Simulated TOMM and AIREC box-lifting tasks (MuJoCo), Gymnasium ids and LeRobot env types.

Importing this package registers the Gymnasium ids (`lerobot_hdpl/TommBoxLift-v0`,
`lerobot_hdpl/AirecBoxLift-v0`) and the LeRobot env types `tomm` and `airec` (configs.py).
Layout: description.py (the robot description interface), box_lift.py (the generic env), task.py
(outcomes), expert.py (keyframe helpers for scripted demonstrators), ik.py (damped least squares),
tomm.py / airec.py (the robots), configs.py (LeRobot EnvConfigs), contact_sheet.py (demo renders).
"""

from lerobot_hdpl._headless import choose_mujoco_gl

choose_mujoco_gl()

from lerobot_hdpl.envs.box_lift import BoxLiftEnv  # noqa: E402
from lerobot_hdpl.envs.description import BoxCondition, Expert, SimRobot  # noqa: E402
from lerobot_hdpl.envs.registry import ENVS, conditions, register_env, robot_class  # noqa: E402
from lerobot_hdpl.envs.airec import AirecBoxLiftEnv  # noqa: E402
from lerobot_hdpl.envs.tomm import TommBoxLiftEnv  # noqa: E402

register_env(TommBoxLiftEnv)
register_env(AirecBoxLiftEnv)

from lerobot_hdpl.envs import configs  # noqa: E402,F401  (LeRobot env types)


def register_gym_envs() -> None:
    """Gymnasium entry point; the ids are registered on import, this only re-asserts them."""
    for env_cls in list(ENVS.values()):
        register_env(env_cls)


__all__ = [
    "BoxCondition",
    "BoxLiftEnv",
    "ENVS",
    "Expert",
    "SimRobot",
    "conditions",
    "register_env",
    "register_gym_envs",
    "robot_class",
]

"""Simulated TOMM and AIREC box-lifting tasks (MuJoCo), Gymnasium ids and LeRobot env types."""


def register_gym_envs() -> None:
    """Gymnasium entry point; the sim modules register their ids when imported."""

"""Shared test fixtures."""

import pytest


@pytest.fixture(autouse=True)
def _isolated_sim_robot_registry():
    """Each test starts with no connected sim robot: a robot some earlier test left connected
    (for instance one that failed before its `disconnect()`) must not answer another test's
    teleoperator lookup."""
    from lerobot_hdpl.robots import sim_registry

    before = dict(sim_registry._ROBOTS)
    sim_registry._ROBOTS.clear()
    yield
    leftover = dict(sim_registry._ROBOTS)
    sim_registry._ROBOTS.clear()
    sim_registry._ROBOTS.update(before)
    for robot in leftover.values():
        try:
            robot.disconnect()
        except Exception:  # already half torn down; the registry entry is gone either way
            pass

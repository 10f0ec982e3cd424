"""Connected sim robots by id, so a teleoperator built separately can reach the robot's env.

`lerobot-record` makes the robot and the teleoperator from two configs and never hands one
to the other; the sim robots register themselves here on `connect()` and the sim
teleoperators (`bimanual_scripted`, `bimanual_keyboard`) look them up by `robot_id`.
"""

from __future__ import annotations

_ROBOTS: dict[str, object] = {}


def register(robot_id: str | None, robot) -> None:
    _ROBOTS[robot_id or ""] = robot


def unregister(robot_id: str | None, robot) -> None:
    if _ROBOTS.get(robot_id or "") is robot:
        del _ROBOTS[robot_id or ""]


def lookup(robot_id: str | None = None):
    """The connected sim robot with this id; with id None, the only connected one."""
    if robot_id is not None and robot_id in _ROBOTS:
        return _ROBOTS[robot_id]
    if robot_id is None and len(_ROBOTS) == 1:
        return next(iter(_ROBOTS.values()))
    known = sorted(k or "<no id>" for k in _ROBOTS) or "none"
    raise LookupError(
        f"no connected sim robot with id {robot_id!r} (connected: {known}). Connect a tomm_sim or "
        "airec_sim robot in this process first, and give the teleoperator the robot's id "
        "(--teleop.robot_id=<the --robot.id>) when more than one is connected."
    )


def connected() -> dict[str, object]:
    return dict(_ROBOTS)

"""The robot description interface: everything the generic box-lifting env needs to know about a robot.

A robot plugs into `BoxLiftEnv` (box_lift.py) by subclassing `SimRobot`: class attributes describe it
(MJCF scene, state/action names, episode length, outcome classes, box conditions); the methods turn an
action into low-level targets, read the sensors and build the scripted expert. See docs/architecture.md,
"Adding a robot".
"""

from __future__ import annotations

import abc
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, ClassVar

import mujoco
import numpy as np

if TYPE_CHECKING:
    from lerobot_hdpl.envs.box_lift import BoxLiftEnv

ASSETS_DIR = Path(__file__).resolve().parent / "assets"
SIDES = ("left", "right")
"""The two arms, in the order every state and action vector lists them (left half first)."""
TABLE_POSITIONS = ("right of centre", "centre", "left of centre")
"""What `BoxCondition.position_index` 0, 1, 2 mean on both robots (the robot's right is -y)."""


@dataclass(frozen=True)
class BoxCondition:
    """One experimental condition: an object at one table position (world frame, metres, kg)."""

    object: str
    """Name of the object, e.g. `cardboard_26cm`."""
    width_m: float
    """Extent along the robot's left-right axis (the dimension both hands squeeze), box-local y."""
    depth_m: float
    """Extent away from the robot, box-local x."""
    height_m: float
    mass_kg: float
    friction: float
    """Sliding friction coefficient of the box surface (the palm pads have 1.0; MuJoCo uses the max)."""
    rgba: tuple[float, float, float, float]
    position: tuple[float, float]
    """Box centre (x, y) on the table."""
    yaw_deg: float = 0.0
    position_index: int = 0
    """Which of the robot's three table positions, named by `TABLE_POSITIONS`."""
    taught: bool = True
    solref: tuple[float, float] = (0.01, 1.0)
    """Contact compliance of the box surface (MuJoCo solref: time constant s, damping ratio); softer
    objects (fabric) have a larger time constant."""

    def with_overrides(self, **overrides) -> BoxCondition:
        """A copy with env-kwarg overrides (`box_width` -> width_m, ...; None means keep)."""
        mapping = {
            "box_width": "width_m",
            "box_depth": "depth_m",
            "box_height": "height_m",
            "box_mass": "mass_kg",
            "box_friction": "friction",
            "box_rgba": "rgba",
            "box_position": "position",
            "box_yaw_deg": "yaw_deg",
            "box_solref": "solref",
        }
        unknown = set(overrides) - set(mapping)
        if unknown:
            raise TypeError(f"unknown box override(s) {sorted(unknown)}; known: {sorted(mapping)}")
        changes = {}
        for key, value in overrides.items():
            if value is None:
                continue
            field = mapping[key]
            if field in ("rgba", "position", "solref"):
                value = tuple(float(v) for v in value)
                expected = {"rgba": 4, "position": 2, "solref": 2}[field]
                if len(value) != expected:
                    raise ValueError(f"{key} needs {expected} numbers, got {len(value)}")
            else:
                value = float(value)
            if field in ("width_m", "depth_m", "height_m", "mass_kg") and not value > 0:
                raise ValueError(f"{key} must be positive, got {value}")
            if field == "friction" and not value >= 0:
                raise ValueError(f"box_friction must be non-negative, got {value}")
            changes[field] = value
        return replace(self, **changes)

    def as_info(self, repetition: int) -> dict:
        """The `info["condition"]` dict of the env contract."""
        info = asdict(self)
        return {
            "object": info["object"],
            "width_m": info["width_m"],
            "position_index": info["position_index"],
            "yaw_deg": info["yaw_deg"],
            "repetition": int(repetition),
            "taught": info["taught"],
        }


def squeeze_axis_of(box_rotation: np.ndarray, condition: BoxCondition) -> tuple[np.ndarray, float]:
    """The horizontal unit vector from the box centre to the face the left hand squeezes, and the
    box's half extent along it: of the box's local x and y axes (the columns of `box_rotation`, 3x3),
    the one closer to world +y, with the width (local y) or depth (local x) that goes with it."""
    local_x, local_y = box_rotation[:, 0].copy(), box_rotation[:, 1].copy()
    if abs(local_y[1]) >= abs(local_x[1]):
        axis, half = local_y, condition.width_m / 2
    else:
        axis, half = local_x, condition.depth_m / 2
    return (-axis if axis[1] < 0 else axis), half


class Expert(abc.ABC):
    """A scripted demonstrator for one episode; built at reset from privileged state."""

    SQUEEZE_DEPTH_M: ClassVar[tuple[float, float]]
    """The range each episode's squeeze depth is drawn from: how far past the box faces the hands are
    commanded (metres). An env's `squeeze_depth_m` replaces it, draw for draw."""
    phase_steps: dict[str, float]
    """The control step each phase of its plan begins at (`expert.PLAN_PHASES`: contact, lift,
    hold, put_down, release, retract): where `lerobot-hdpl handover` gives a policy the robot."""
    squeeze_depth_m: float
    """This episode's squeeze depth."""

    @abc.abstractmethod
    def action(self, step: int) -> np.ndarray:
        """The command to send at control step `step` (0-based, the step about to be taken)."""


class SimRobot(abc.ABC):
    """A simulated robot for the box-lifting task. One instance per env, bound to its MjModel.

    Class attributes (all required):
    """

    name: ClassVar[str]
    """Short name (`tomm`, `airec`): the LeRobot env type and `conditions(robot, ...)` key."""
    gym_id: ClassVar[str]
    """Gymnasium id, e.g. `lerobot_hdpl/TommBoxLift-v0`."""
    scene_file: ClassVar[str]
    """MJCF scene under envs/assets/, which includes the robot file and box_task.xml."""
    state_names: ClassVar[tuple[str, ...]]
    action_names: ClassVar[tuple[str, ...]]
    episode_steps: ClassVar[int]
    """Control steps per episode at 10 Hz (TOMM 180, AIREC 151)."""
    outcome_names: ClassVar[tuple[str, ...]]
    """Outcome classes (`success` first, `fail` last); `force_error` or `fall` in between."""
    force_limit_n: ClassVar[float | None]
    """A hand force above this stops the low-level controller (`force_error`); None: no limit."""
    camera_name: ClassVar[str] = "head_camera"
    """Head camera; rendered once per step at (64, 128) and cropped into left / right 64x64."""
    left_contact_geoms: ClassVar[tuple[str, ...]]
    right_contact_geoms: ClassVar[tuple[str, ...]]
    """Geoms whose contacts with the box count as that hand holding it (grasp detection)."""
    hand_sites: ClassVar[tuple[str, str]]
    """The left and the right hand's reference site (the IK target), whose heights the lift figure draws."""
    task_description: ClassVar[str]
    conditions: ClassVar[dict[str, tuple[BoxCondition, ...]]]
    """Task name (`--env.task`) -> the conditions it covers, in cycling order."""
    default_task: ClassVar[str] = "taught"
    supports_guarded_close: ClassVar[bool] = False
    """Whether its demonstrator can close by touch (`BoxLiftEnv.guarded_close`)."""
    supports_close_refinements: ClassVar[bool] = False
    """Whether its guarded close can also hesitate (`close_hesitation_steps`) and squeeze to a felt
    force (`squeeze_by_force`, `squeeze_overpress_m`), which read a palm force sensor (TOMM's)."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model

    @property
    @abc.abstractmethod
    def action_low(self) -> np.ndarray:
        """Lower bound of the action space; actions are clamped to [action_low, action_high]."""

    @property
    @abc.abstractmethod
    def action_high(self) -> np.ndarray: ...

    @abc.abstractmethod
    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> np.ndarray:
        """Put the robot in its start pose (qpos, ctrl) after mj_resetData; return the command that
        holds that pose (the q0 of the first Eq. 3 interpolation)."""

    @abc.abstractmethod
    def apply_command(self, data: mujoco.MjData, command: np.ndarray) -> None:
        """One 50 Hz low-level tick: turn an (interpolated) command into actuator targets (data.ctrl)."""

    @abc.abstractmethod
    def read_state(self, data: mujoco.MjData) -> np.ndarray:
        """The state vector named by `state_names` (float32)."""

    @abc.abstractmethod
    def hand_forces(self, data: mujoco.MjData) -> np.ndarray:
        """One force magnitude per hand (left, right), checked against `force_limit_n` at 50 Hz."""

    @abc.abstractmethod
    def commanded_hand_points(self, command: np.ndarray) -> np.ndarray:
        """(2, 3): where `command` puts the left and right `hand_sites` (world frame, m), were the
        low level to reach it (privileged, for figures: whether the hands are told to keep squeezing)."""

    @abc.abstractmethod
    def make_expert(self, env: BoxLiftEnv, rng: np.random.Generator) -> Expert:
        """The scripted demonstrator for the episode just reset (privileged: env.condition,
        env.box_start_pos, the model); its variety comes from `rng` (drawn from the reset seed)."""

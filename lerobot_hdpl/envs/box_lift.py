"""The generic bimanual box-lifting Gymnasium env; a `SimRobot` (description.py) makes it TOMM or AIREC.

One `step(action)` is one 10 Hz policy step: the action is the next command; the low level moves from
the previous command to it by Eq. 3 at 50 Hz (`lerobot_hdpl.control.interpolation_waypoints`), each
50 Hz target being turned into actuator targets by the robot (`SimRobot.apply_command`), with
`PHYSICS_STEPS_PER_TICK` MuJoCo steps of 2 ms below each tick. The hand forces are checked against the
robot's limit at every 50 Hz tick, like a real low-level controller. The head camera is rendered once
per step and cropped into the left and right 64x64 images.

Bad input: an action of the wrong shape, or with NaN / inf, raises ValueError naming the problem; a
finite action outside the action space is clamped element-wise into [action_low, action_high] (the
documented workspace / joint-limit rule of each robot), and `info["action_clamped"]` says so.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import lerobot_hdpl._headless as _headless

_headless.choose_mujoco_gl()

import gymnasium as gym  # noqa: E402
import mujoco  # noqa: E402
import numpy as np  # noqa: E402

from lerobot_hdpl.control import LOW_LEVEL_RATE_HZ, interpolation_waypoints  # noqa: E402
from lerobot_hdpl.envs.description import ASSETS_DIR, BoxCondition, Expert, SimRobot, squeeze_axis_of  # noqa: E402
from lerobot_hdpl.envs.expert import EASED_GRIP_DEPTH_M  # noqa: E402
from lerobot_hdpl.envs.task import RUNAWAY_SPEED, RUNNING, EpisodeMonitor  # noqa: E402

IMAGE_SIZE = 64
"""Height and width of each side's image (paper: 64x64x3 per side)."""
PHYSICS_TIMESTEP_S = 0.002
PHYSICS_STEPS_PER_TICK = int(round(1.0 / LOW_LEVEL_RATE_HZ / PHYSICS_TIMESTEP_S))
"""MuJoCo steps per 50 Hz low-level tick (10 x 2 ms)."""
DEFAULT_POSITION_JITTER_M = 0.005
"""Box placement noise (uniform, each horizontal axis) per episode, like a person putting it on a mark."""
MAX_POSITION_JITTER_M = 0.05
"""At this the placements around neighbouring table marks (5 cm apart) already overlap by half."""
REST_HEIGHT_EPS_M = 0.0005
"""The box is placed this far above the table so it settles without initial penetration."""


_BAD_STATE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)


def _yaw_quat(yaw_deg: float) -> np.ndarray:
    half = np.radians(yaw_deg) / 2.0
    return np.array([np.cos(half), 0.0, 0.0, np.sin(half)])


MAX_SQUEEZE_DEPTH_M = 0.06
"""Deeper than this past a box face the hands would cross most of the narrowest box."""


def checked_squeeze_depth(depth_m) -> tuple[float, float] | None:
    """`(low, high)` metres as floats, or None; a clear error for anything else."""
    if depth_m is None:
        return None
    try:
        low, high = (float(v) for v in depth_m)
    except (TypeError, ValueError):
        raise ValueError(f"squeeze_depth_m must be two numbers (low, high) in metres, got {depth_m!r}") from None
    if not (0.0 <= low <= high <= MAX_SQUEEZE_DEPTH_M):
        raise ValueError(f"squeeze_depth_m must satisfy 0 <= low <= high <= {MAX_SQUEEZE_DEPTH_M} m, got ({low}, {high})")
    return low, high


EASED_GRIP_DEPTH_RANGE_M = (-0.02, 0.01)
"""Eased grips from 2 cm clear of the faces to 1 cm inside them (both demonstrators squeeze 14 mm or more)."""


def checked_eased_grip_depth(depth_m, ease_grip: bool) -> float:
    """The eased grip's depth in metres (`EASED_GRIP_DEPTH_M` for None); a clear error otherwise."""
    if depth_m is None:
        return EASED_GRIP_DEPTH_M
    if not ease_grip:
        raise ValueError("eased_grip_depth_m is the depth of the eased grip: it needs ease_grip=True")
    low, high = EASED_GRIP_DEPTH_RANGE_M
    try:
        depth = float(depth_m)
    except (TypeError, ValueError):
        raise ValueError(f"eased_grip_depth_m must be a number of metres, got {depth_m!r}") from None
    if not low <= depth <= high:  # also refuses nan
        raise ValueError(f"eased_grip_depth_m must be within {low}..{high} m (negative: clear of the faces), got {depth}")
    return depth


def checked_position_jitter(jitter_m) -> float:
    """The box placement noise in metres (`DEFAULT_POSITION_JITTER_M` for None); a clear error for
    anything but 0..MAX_POSITION_JITTER_M."""
    if jitter_m is None:
        return DEFAULT_POSITION_JITTER_M
    try:
        jitter = float(jitter_m)
    except (TypeError, ValueError):
        raise ValueError(f"position_jitter_m must be a number of metres, got {jitter_m!r}") from None
    if not 0.0 <= jitter <= MAX_POSITION_JITTER_M:  # also refuses nan
        raise ValueError(f"position_jitter_m must be within 0..{MAX_POSITION_JITTER_M} m, got {jitter}")
    return jitter


MAX_CLOSE_HESITATION_STEPS = 10.0
"""Two pauses this long per hand still fit TOMM's guarded-close plan inside its 180-step episode."""


def checked_close_hesitation(steps, guarded_close: bool) -> float:
    """The longest pause, in control steps, of the guarded close's hesitations (0: none); a clear
    error for anything but 0..MAX_CLOSE_HESITATION_STEPS, or a pause without `guarded_close`."""
    try:
        hesitation = float(steps or 0.0)
    except (TypeError, ValueError):
        raise ValueError(f"close_hesitation_steps must be a number of control steps, got {steps!r}") from None
    if not 0.0 <= hesitation <= MAX_CLOSE_HESITATION_STEPS:  # also refuses nan
        raise ValueError(f"close_hesitation_steps must be within 0..{MAX_CLOSE_HESITATION_STEPS:g} steps, "
                         f"got {hesitation}")
    if hesitation and not guarded_close:
        raise ValueError("close_hesitation_steps pauses the guarded close: it needs guarded_close=True")
    return hesitation


MAX_SQUEEZE_OVERPRESS_M = 0.02
"""TOMM's palm pad has 3 cm of travel and a 7-12 N squeeze uses 14-24 mm of it: pressed further the pad
bottoms out, and both hands 20 mm past their squeeze already reach the 30 N limit most times."""


def checked_squeeze_overpress(overpress_m, squeeze_by_force: bool) -> float:
    """The deepest over-press of `squeeze_overpress_m`, in metres (0: none); a clear error for
    anything but 0..MAX_SQUEEZE_OVERPRESS_M, or an over-press without `squeeze_by_force`."""
    try:
        overpress = float(overpress_m or 0.0)
    except (TypeError, ValueError):
        raise ValueError(f"squeeze_overpress_m must be a number of metres, got {overpress_m!r}") from None
    if not 0.0 <= overpress <= MAX_SQUEEZE_OVERPRESS_M:  # also refuses nan
        raise ValueError(f"squeeze_overpress_m must be within 0..{MAX_SQUEEZE_OVERPRESS_M:g} m, got {overpress}")
    if overpress and not squeeze_by_force:
        raise ValueError("squeeze_overpress_m pushes past the squeeze by force's: it needs squeeze_by_force=True")
    return overpress


class BoxLiftEnv(gym.Env):
    """Bimanual box lifting with one `SimRobot`; subclasses set `robot_cls` (see tomm.py)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}
    robot_cls: type[SimRobot]

    def __init__(
        self,
        task: str | None = None,
        render_mode: str | None = "rgb_array",
        episode_steps: int | None = None,
        position_jitter_m: float | None = DEFAULT_POSITION_JITTER_M,
        outcome_log: str | None = None,
        ease_grip: bool = False,
        squeeze_depth_m: tuple[float, float] | None = None,
        eased_grip_depth_m: float | None = None,
        guarded_close: bool = False,
        close_hesitation_steps: float = 0.0,
        squeeze_by_force: bool = False,
        squeeze_overpress_m: float = 0.0,
        stay_after_release: bool = False,
        **box_overrides,
    ):
        super().__init__()
        robot_cls = self.robot_cls
        self.task = task or robot_cls.default_task
        if self.task not in robot_cls.conditions:
            raise ValueError(f"unknown {robot_cls.name} task {self.task!r}; choose from {sorted(robot_cls.conditions)}")
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be 'rgb_array' or None, got {render_mode!r}")
        self.render_mode = render_mode
        self.episode_steps = int(episode_steps or robot_cls.episode_steps)
        self.position_jitter_m = checked_position_jitter(position_jitter_m)
        # JSONL file that gets one line per finished episode (seed, condition, outcome): LeRobot's
        # eval loop keeps only `is_success`, the reproduction needs the paper's outcome classes.
        self.outcome_log = Path(outcome_log) if outcome_log else None
        # The demonstrator relaxes its squeeze while the set-down box settles, before it lets go.
        # Without it a firm, still squeeze at table height comes before both the lift and the
        # release, and nothing a policy senses tells the two apart (docs/investigations.md).
        self.ease_grip = bool(ease_grip)
        # The demonstrator's squeeze-depth range instead of its own (`Expert.SQUEEZE_DEPTH_M`): how
        # hard a grasp it hands over (`lerobot-hdpl handover --squeeze-depth-mm`) or records.
        self.squeeze_depth_m = checked_squeeze_depth(squeeze_depth_m)
        # With ease_grip: how far inside the faces the hands relax to (None: `EASED_GRIP_DEPTH_M`).
        self.eased_grip_depth_m = checked_eased_grip_depth(eased_grip_depth_m, self.ease_grip)
        # The demonstrator reaches a pre-grasp pose fixed on the table and closes each hand until it
        # touches the box: the close ends at the touch a policy senses, not at a time.
        if guarded_close and not robot_cls.supports_guarded_close:
            raise ValueError(f"guarded_close: the {robot_cls.name} demonstrator has no guarded close")
        if (close_hesitation_steps or squeeze_by_force or squeeze_overpress_m) and not robot_cls.supports_close_refinements:
            raise ValueError(f"close_hesitation_steps, squeeze_by_force and squeeze_overpress_m: the {robot_cls.name} "
                             "demonstrator's guarded close has none of them (TOMM's only)")
        self.guarded_close = bool(guarded_close)
        # With guarded_close: each hand pauses up to this many steps before its close and again
        # part-way through it, each pause drawn on its own, as a teleoperator hesitates. Closing
        # late, stopping short and waiting at a face for the other hand are then in the data, and a
        # close that ends at a time rather than at the touch does not fit it.
        self.close_hesitation_steps = checked_close_hesitation(close_hesitation_steps, self.guarded_close)
        # With guarded_close: from the touch until the set-down box has settled, each hand presses by
        # how far its palm's force is from the force the plan's squeeze would give (TOMM's palm pad
        # is a spring), step by step, as a teleoperator squeezing by feel: the command is then a
        # function of the sensed force, and a hand short of the force it wants is shown the press
        # that corrects it (only over the forces the demonstrations reach, under 13 N: a policy
        # trained on them still presses on past them; docs/investigations.md, "Squeezing by feel").
        if squeeze_by_force and not self.guarded_close:
            raise ValueError("squeeze_by_force presses from the guarded close's touch: it needs guarded_close=True")
        self.squeeze_by_force = bool(squeeze_by_force)
        # With squeeze_by_force: the demonstrator's hands are pushed up to this far past their
        # squeeze for a few steps at a time, in the command sent only (`expert_overpress`); what it
        # records is the regulator's, so the back-off from a force well over its own is in the data
        # (as DART puts the way back from a wandered path there).
        self.squeeze_overpress_m = checked_squeeze_overpress(squeeze_overpress_m, self.squeeze_by_force)
        # The demonstrator's opened hands stay beside the put-back box to the episode's end instead
        # of going home. Taken home, the arms retrace the reach backwards over the same table, box
        # and open hands, so a policy that loses its place along the reach is shown a way back
        # there, and one run of a recipe reaches while another turns home (docs/investigations.md).
        self.stay_after_release = bool(stay_after_release)
        self._episode_seed: int | None = None
        self._episode_logged = False
        # Validate the overrides once now, so a bad kwarg fails at construction.
        self._box_overrides = dict(box_overrides)
        self._conditions = tuple(c.with_overrides(**self._box_overrides) for c in robot_cls.conditions[self.task])

        self.model = mujoco.MjModel.from_xml_path(str(ASSETS_DIR / robot_cls.scene_file))
        self.model.opt.timestep = PHYSICS_TIMESTEP_S
        self.data = mujoco.MjData(self.model)
        self.robot = robot_cls(self.model)
        m = self.model
        self._box_body = m.body("box").id
        self._box_geom = m.geom("box_geom").id
        self._box_qpos = m.jnt_qposadr[m.joint("box_joint").id]
        self._box_dof = m.jnt_dofadr[m.joint("box_joint").id]
        self._camera = m.camera(robot_cls.camera_name).id
        mujoco.mj_forward(m, self.data)
        table = m.geom("table_top").id
        self.table_top_z = float(self.data.geom_xpos[table][2] + m.geom_size[table][2])
        self._side_geoms = [
            np.array([m.geom(n).id for n in robot_cls.left_contact_geoms]),
            np.array([m.geom(n).id for n in robot_cls.right_contact_geoms]),
        ]
        self._hand_site_ids = np.array([m.site(name).id for name in robot_cls.hand_sites])
        self._side_of_geom = np.full(m.ngeom, -1)
        for side, ids in enumerate(self._side_geoms):
            self._side_of_geom[ids] = side
        self._wrench = np.zeros(6)
        self._renderer = None
        # What the camera sees: geoms only (no sites, no rangefinder rays).
        self._scene_option = mujoco.MjvOption()
        self._scene_option.sitegroup[:] = 0
        self._scene_option.flags[mujoco.mjtVisFlag.mjVIS_RANGEFINDER] = 0

        n_state = len(robot_cls.state_names)
        image = gym.spaces.Box(0, 255, (IMAGE_SIZE, IMAGE_SIZE, 3), dtype=np.uint8)
        self.observation_space = gym.spaces.Dict(
            {
                "pixels": gym.spaces.Dict({"left": image, "right": image}),
                "agent_pos": gym.spaces.Box(-np.inf, np.inf, (n_state,), dtype=np.float32),
            }
        )
        self.action_space = gym.spaces.Box(
            self.robot.action_low.astype(np.float32), self.robot.action_high.astype(np.float32), dtype=np.float32
        )
        self.state_names = list(robot_cls.state_names)
        self.action_names = list(robot_cls.action_names)
        self.task_description = robot_cls.task_description
        self._frame = np.zeros((IMAGE_SIZE, 2 * IMAGE_SIZE, 3), dtype=np.uint8)
        self._step_count = 0
        self._monitor: EpisodeMonitor | None = None
        self._expert: Expert | None = None
        self.condition: BoxCondition = self._conditions[0]
        self.condition_info: dict = {}
        self.box_start_pos = np.zeros(3)

    # ----------------------------------------------------------------------------------- episode
    @property
    def n_conditions(self) -> int:
        return len(self._conditions)

    @property
    def task_conditions(self) -> tuple[BoxCondition, ...]:
        """This env's conditions (its task's, with the box overrides applied), in seed-cycling order."""
        return self._conditions

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._episode_seed = None if seed is None else int(seed)
        self._episode_logged = False
        options = options or {}
        n = self.n_conditions
        if "condition_index" in options:
            index = int(options["condition_index"])
            if not 0 <= index < n:
                raise ValueError(f"condition_index {index} out of range for task {self.task!r} ({n} conditions)")
        elif seed is not None:
            index = int(seed) % n
        else:
            index = int(self.np_random.integers(n))
        if "repetition" in options:
            repetition = int(options["repetition"])
        else:
            repetition = int(seed) // n if seed is not None else 0
        self.condition = self._conditions[index]
        self.condition_info = self.condition.as_info(repetition)

        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._configure_box(self.condition)
        jitter = self.np_random.uniform(-self.position_jitter_m, self.position_jitter_m, 2)
        x, y = np.asarray(self.condition.position) + jitter
        z = self.table_top_z + self.condition.height_m / 2.0 + REST_HEIGHT_EPS_M
        d.qpos[self._box_qpos : self._box_qpos + 3] = (x, y, z)
        d.qpos[self._box_qpos + 3 : self._box_qpos + 7] = _yaw_quat(self.condition.yaw_deg)
        robot_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        self._command = np.asarray(self.robot.reset(d, robot_rng), dtype=np.float64)
        mujoco.mj_forward(m, d)
        self.box_start_pos = d.qpos[self._box_qpos : self._box_qpos + 3].copy()
        self._monitor = EpisodeMonitor(self.robot.outcome_names, self.box_start_pos)
        self._step_count = 0
        self._last_clamped = False
        expert_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
        self._expert = self.robot.make_expert(self, expert_rng)
        obs = self._observe()
        return obs, self._info()

    def _configure_box(self, c: BoxCondition) -> None:
        """Writes the box's size, mass, inertia, friction, compliance and colour into the model."""
        m = self.model
        half = np.array([c.depth_m, c.width_m, c.height_m]) / 2.0
        g, b = self._box_geom, self._box_body
        m.geom_size[g] = half
        m.geom_rbound[g] = float(np.linalg.norm(half))
        m.geom_aabb[g] = np.concatenate([np.zeros(3), half])
        m.geom_friction[g][0] = c.friction
        m.geom_solref[g] = c.solref
        m.geom_rgba[g] = c.rgba
        m.body_mass[b] = c.mass_kg
        sq = (2.0 * half) ** 2
        m.body_inertia[b] = c.mass_kg / 12.0 * np.array([sq[1] + sq[2], sq[0] + sq[2], sq[0] + sq[1]])
        mujoco.mj_setConst(m, self.data)

    def step(self, action):
        if self._monitor is None:
            raise RuntimeError("call reset() before step()")
        target = self._validate_action(action)
        if self._monitor.done:
            # Stepping a finished episode changes nothing (the low level has stopped).
            return self._observe(), 0.0, True, False, self._info()
        m, d = self.model, self.data
        last_good = (d.qpos.copy(), d.qvel.copy(), d.act.copy(), d.ctrl.copy(), d.time)
        reached = self._command
        for waypoint in interpolation_waypoints(self._command, target):
            self.robot.apply_command(d, waypoint)
            warnings_before = self._bad_state_warnings()
            mujoco.mj_step(m, d, nstep=PHYSICS_STEPS_PER_TICK)
            problem = self._instability(warnings_before)
            if problem:
                # Restore the last sane state so observations stay finite, then end the episode.
                d.qpos[:], d.qvel[:], d.act[:], d.ctrl[:] = last_good[:4]
                d.time = last_good[4]
                mujoco.mj_forward(m, d)
                self._monitor.mark_unstable(problem)
                break
            reached = waypoint
            if self._monitor.force_exceeded(self.robot.hand_forces(d), self.robot.force_limit_n):
                break  # the low-level controller stops: hold where we are
        self._command = np.asarray(reached, dtype=np.float64)
        self._step_count += 1
        if not self._monitor.done:
            box_pos = d.qpos[self._box_qpos : self._box_qpos + 3]
            box_vel = d.qvel[self._box_dof : self._box_dof + 3]
            self._monitor.update(box_pos, box_vel, self.box_hold_forces())
        truncated = False
        if not self._monitor.done and self._step_count >= self.episode_steps:
            self._monitor.finish(d.qpos[self._box_qpos : self._box_qpos + 3], float(d.xmat[self._box_body][8]))
            truncated = True  # time ran out; finish() decided the outcome
        terminated = self._monitor.done and not truncated
        obs = self._observe()
        reward = 1.0 if self._monitor.outcome == "success" else 0.0
        info = self._info()
        if self._monitor.done and self.outcome_log is not None and not self._episode_logged:
            self._log_outcome(info)
        return obs, reward, terminated, truncated, info

    def _log_outcome(self, info: dict) -> None:
        """Append this finished episode to `outcome_log` (one JSON object per line)."""
        self._episode_logged = True
        # the episode's info as it ended, less what only describes its last step
        record = {"seed": self._episode_seed, "task": self.task,
                  **{k: v for k, v in info.items() if k != "action_clamped"}}
        self.outcome_log.parent.mkdir(parents=True, exist_ok=True)
        with open(self.outcome_log, "a") as f:  # one short write per line: safe with parallel envs
            f.write(json.dumps(record) + "\n")

    def _validate_action(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        expected = self.action_space.shape
        if a.shape != expected:
            if a.size == expected[0] and a.ndim > 1 and a.shape[0] == 1:
                a = a.reshape(expected)  # a batch of one, as a policy returns it
            else:
                raise ValueError(
                    f"{self.robot_cls.name} action must have shape {expected} ({', '.join(self.action_names)}), "
                    f"got shape {a.shape}"
                )
        bad = ~np.isfinite(a)
        if bad.any():
            names = [self.action_names[i] for i in np.flatnonzero(bad)]
            raise ValueError(f"{self.robot_cls.name} action has NaN or inf in {names}: {a.tolist()}")
        clipped = np.clip(a, self.robot.action_low, self.robot.action_high)
        self._last_clamped = bool(np.any(clipped != a))
        return clipped

    def _bad_state_warnings(self) -> int:
        """MuJoCo's count of bad qpos / qvel / qacc / ctrl events (it resets the data on each)."""
        w = self.data.warning
        return sum(w[k].number for k in _BAD_STATE_WARNINGS)

    def _instability(self, warnings_before: int) -> str:
        d = self.data
        if self._bad_state_warnings() > warnings_before:
            return "MuJoCo reported NaN, inf or huge values in the state (it reset the simulation)"
        if not (np.all(np.isfinite(d.qpos)) and np.all(np.isfinite(d.qvel))):
            return "non-finite state"
        if float(np.max(np.abs(d.qvel))) > RUNAWAY_SPEED:
            return f"runaway velocity {float(np.max(np.abs(d.qvel))):.3g}"
        return ""

    # ------------------------------------------------------------------------------ observation
    def box_hold_forces(self) -> np.ndarray:
        """Normal force on the box from the left and the right hand's contact geoms (privileged)."""
        m, d = self.model, self.data
        forces = np.zeros(2)
        if d.ncon == 0:
            return forces
        geom = d.contact.geom[: d.ncon]
        box = self._box_geom
        touching = np.flatnonzero((geom[:, 0] == box) | (geom[:, 1] == box))
        for i in touching:
            side = self._side_of_geom[geom[i, 0] + geom[i, 1] - box]
            if side >= 0:
                mujoco.mj_contactForce(m, d, int(i), self._wrench)
                forces[side] += abs(self._wrench[0])
        return forces

    def _render_frame(self) -> np.ndarray:
        if self._renderer is None:
            try:
                self._renderer = mujoco.Renderer(self.model, IMAGE_SIZE, 2 * IMAGE_SIZE)
            except mujoco.FatalError as err:
                raise RuntimeError(
                    f"MuJoCo could not open an OpenGL context (MUJOCO_GL={os.environ.get('MUJOCO_GL')!r}). MuJoCo "
                    "fixes its backend when it is first imported: import lerobot_hdpl before mujoco, or set "
                    "MUJOCO_GL=egl (headless) yourself."
                ) from err
        self._renderer.update_scene(self.data, camera=self._camera, scene_option=self._scene_option)
        return self._renderer.render()

    def _observe(self) -> dict:
        self._frame = self._render_frame()
        state = np.asarray(self.robot.read_state(self.data), dtype=np.float32)
        return {
            "pixels": {
                "left": np.ascontiguousarray(self._frame[:, :IMAGE_SIZE]),
                "right": np.ascontiguousarray(self._frame[:, IMAGE_SIZE:]),
            },
            "agent_pos": state,
        }

    def _info(self) -> dict:
        mon = self._monitor
        return {
            "outcome": mon.outcome,
            "is_success": mon.outcome == "success",
            "both_grasped": mon.both_grasped,
            "both_reached": mon.both_reached,
            "lifted": mon.lifted,
            "condition": dict(self.condition_info),
            "step": self._step_count,
            "max_force_n": mon.max_force_n,
            "max_lift_m": mon.max_lift_m,
            "box_offset_m": mon.offset_m(self.box_pos),
            "unstable": mon.unstable,
            "end_reason": mon.end_reason,
            "action_clamped": self._last_clamped,
        }

    # ----------------------------------------------------------------------------------- extras
    @property
    def expert(self) -> Expert:
        """This episode's scripted demonstrator, made at reset. Assign another (or edit its plan) to
        script a variation of the demonstration: a wrong aim, a late hand, a too-deep squeeze."""
        if self._expert is None:
            raise RuntimeError("call reset() before using the expert")
        return self._expert

    @expert.setter
    def expert(self, expert: Expert) -> None:
        if not callable(getattr(expert, "action", None)):
            raise TypeError(f"expert must have an action(step) method, got {type(expert).__name__}")
        self._expert = expert

    def expert_action(self) -> np.ndarray:
        """The scripted demonstrator's next command (float32, the action space's shape)."""
        a = np.asarray(self.expert.action(self._step_count), dtype=np.float64)
        return np.clip(a, self.robot.action_low, self.robot.action_high).astype(np.float32)

    def expert_overpress(self) -> np.ndarray:
        """What to add to `expert_action()` in the command sent, not the one recorded, at this step:
        the demonstrator's over-presses with `squeeze_overpress_m` (zeros otherwise)."""
        overpress = getattr(self.expert, "overpress", None)
        if not self.squeeze_overpress_m or overpress is None:
            return np.zeros(self.action_space.shape, dtype=np.float64)
        return np.asarray(overpress(self._step_count), dtype=np.float64)

    @property
    def outcome(self) -> str:
        return self._monitor.outcome if self._monitor else RUNNING

    @property
    def lifted(self) -> bool:
        """Both hands have held the box `LIFT_MIN_M` above its start (at some step of this episode)."""
        return bool(self._monitor and self._monitor.lifted)

    def push_box(self, force_n) -> None:
        """Hold an external force (world frame, newtons, at the box's centre) on the box until it is
        changed; reset() clears it. For disturbance tests (experiments/disturbance.py)."""
        self.data.xfrc_applied[self._box_body, :3] = np.asarray(force_n, dtype=np.float64)

    @property
    def both_grasped(self) -> bool:
        """Both hands have held the box at once (at some step of this episode)."""
        return bool(self._monitor and self._monitor.both_grasped)

    @property
    def last_command(self) -> np.ndarray:
        """The command the low level last reached (the action's units; the home pose after reset)."""
        return self._command.copy()

    @property
    def box_pos(self) -> np.ndarray:
        return self.data.qpos[self._box_qpos : self._box_qpos + 3].copy()

    @property
    def box_tilt_deg(self) -> float:
        """Angle between the box's vertical axis and the world's (degrees): 0 while it sits level."""
        return float(np.degrees(np.arccos(np.clip(self.data.xmat[self._box_body][8], -1.0, 1.0))))

    @property
    def hand_positions_m(self) -> np.ndarray:
        """(2, 3): the left and right hand points in the world frame (m; y to the robot's left)
        (privileged, for figures: whether the reach follows where the box stands)."""
        return self.data.site_xpos[self._hand_site_ids].copy()

    @property
    def face_gaps_m(self) -> np.ndarray:
        """Each hand point's distance (m) outside the box face on its side, along the box's squeeze
        axis (`squeeze_axis_of`: its width axis, or its depth axis for a box turned across, as AIREC's
        untaught one; the left hand's face is on the box's +y side); negative once the hand is
        pressed past the face (privileged, for figures: whether the hands closed to this box)."""
        return self._gaps_outside_faces(self.hand_positions_m)

    @property
    def commanded_face_gaps_m(self) -> np.ndarray:
        """`face_gaps_m` of the hand points the last command asks for (`SimRobot.commanded_hand_points`),
        from the box where it is now: how deep the hands are told to press past the faces (privileged)."""
        return self._gaps_outside_faces(self.robot.commanded_hand_points(self._command))

    def _gaps_outside_faces(self, hand_points: np.ndarray) -> np.ndarray:
        axis, half = squeeze_axis_of(self.data.xmat[self._box_body].reshape(3, 3), self.condition)
        across = (hand_points - self.box_pos) @ axis
        return np.array([across[0], -across[1]]) - half

    @property
    def heights(self) -> np.ndarray:
        """Heights above the table top (m) of the left hand, the right hand and the box's bottom face
        (privileged, for figures: whether the two hands lift together)."""
        hands = self.hand_positions_m[:, 2]
        box_bottom = self.box_pos[2] - self.condition.height_m / 2.0
        return np.array([*hands, box_bottom]) - self.table_top_z

    def render(self):
        if self.render_mode is None:
            return None
        return self._frame.copy()

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None


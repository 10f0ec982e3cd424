"""TOMM (paper Experiment 1): two UR5 arms commanded by Cartesian hand positions, palm skin force and
proximity, cardboard boxes 26 / 32 cm (taught) and 22 cm (untaught) at three table positions.

Low level: each 50 Hz hand-position target goes through damped-least-squares IK with the hand
orientation held fixed (palms facing each other, fingers forward) to UR5 joint position targets,
which move at most at the UR5's joint speed limit (180 deg/s).
Workspace rule: each hand target is clamped element-wise into the box [TOMM_ACTION_LOW, TOMM_ACTION_HIGH]
(x 0.30-0.72 m, each hand from 40 cm out on its own side to 10 cm past the middle, z from 1 cm above
the table for the palm to 1.15 m), all of which the hands reach with their fixed orientation.
"""

from __future__ import annotations

import mujoco
import numpy as np

from lerobot_hdpl.envs.box_lift import BoxLiftEnv
from lerobot_hdpl.envs.description import SIDES, BoxCondition, Expert, SimRobot
from lerobot_hdpl.envs.expert import KeyframeTrajectory, end_pose, plan_phase_steps
from lerobot_hdpl.envs.ik import DampedLeastSquaresIK, IKChain

UR5_JOINTS = ("shoulder_pan", "shoulder_lift", "elbow", "wrist_1", "wrist_2", "wrist_3")

TABLE_TOP_Z = 0.75
SIDE_SIGNS = (1.0, -1.0)
"""Which side of the box along its width axis each hand (left, right, as `SIDES`) stands on: the
left on +y, the right on -y; a hand closes towards the box against its sign."""
"""Table top height in box_task.xml (checked against the model at bind time)."""
HOME_HAND_POSITIONS = (np.array([0.40, 0.30, 0.90]), np.array([0.40, -0.30, 0.90]))
"""Start pose of the hand points: in front of the shoulders, above the table, hands apart."""
HOME_JOINTS = (
    np.array([0.288, -0.827, 1.973, -1.146, -2.854, 0.0]),
    np.array([-0.288, -2.314, -1.973, -1.996, 2.854, -3.142]),
)
"""UR5 joint angles reaching HOME_HAND_POSITIONS with the hand orientation below, elbows up
(found once by IK from random starts; the IK warm-starts from here, so it stays on this branch)."""
HAND_ROTATIONS = (
    np.column_stack([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
    np.column_stack([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
)
"""Fixed hand orientations (columns: fingers, thumb side, palm normal): palms face each other."""

PALM_HALF_HEIGHT_M = 0.045
"""Half the palm pad's vertical extent (tomm.xml: the pad is 9 cm tall)."""
TABLE_CLEARANCE_M = 0.01
"""The lowest hand target keeps the palm pad this far above the table top."""
HAND_Z_MIN = TABLE_TOP_Z + PALM_HALF_HEIGHT_M + TABLE_CLEARANCE_M
TOMM_ACTION_LOW = np.array([0.30, -0.10, HAND_Z_MIN, 0.30, -0.40, HAND_Z_MIN])
TOMM_ACTION_HIGH = np.array([0.72, 0.40, 1.15, 0.72, 0.10, 1.15])
"""Workspace clamp for (left xyz, right xyz) hand targets, metres, world frame: x from the table's front
edge to 0.72 m, each hand from 40 cm out on its own side to 10 cm past the middle, z from 1 cm above the
table (for the palm pad) to 1.15 m. Every point of this box is reachable with the fixed hand orientation (tested at its
corners), so clamping into it is the whole rule."""

PROXIMITY_RANGE_M = 0.10
"""Proximity reading saturates here (also when nothing is in front of the palm)."""
PAD_HALF_THICKNESS_M = 0.01
"""The rangefinder sits at the pad centre (tomm.xml); this is subtracted to measure from the surface."""
FORCE_LIMIT_N = 30.0
"""Hand force that stops the low-level controller (force_error)."""
PALM_PAD_STIFFNESS_N_M = 500.0
"""The palm pad's spring (tomm.xml, over its 3 cm of travel): newtons of palm force per metre pressed."""
UR5_JOINT_SPEED_RAD_S = np.pi
"""UR5 joint speed limit (180 deg/s): the joint targets sent to the servos move at most this fast, as
the real arm's controller enforces; a far jump in one command becomes a fast but bounded motion."""
LOW_LEVEL_TICK_S = 0.02
IK_ITERATIONS_PER_TICK = 1
"""Warm-started DLS iterations per 50 Hz tick; the residual of a fast target is caught up next tick."""

CARDBOARD_RGBA = (0.72, 0.55, 0.36, 1.0)
BOX_DEPTH_M = 0.20
BOX_HEIGHT_M = 0.16
BOX_MASS_KG = 0.35
CARDBOARD_FRICTION = 1.0
BOX_POSITIONS = ((0.56, -0.05), (0.60, 0.0), (0.54, 0.05))
"""The three table positions (box centre x, y): right of centre, centre and farther, left of centre."""
EPISODE_STEPS = 180


def _cardboard(width_m: float, taught: bool) -> tuple[BoxCondition, ...]:
    return tuple(
        BoxCondition(
            object=f"cardboard_{round(width_m * 100)}cm",
            width_m=width_m,
            depth_m=BOX_DEPTH_M,
            height_m=BOX_HEIGHT_M,
            mass_kg=BOX_MASS_KG,
            friction=CARDBOARD_FRICTION,
            rgba=CARDBOARD_RGBA,
            position=pos,
            position_index=i,
            taught=taught,
        )
        for i, pos in enumerate(BOX_POSITIONS)
    )


BOX_26CM = _cardboard(0.26, taught=True)
BOX_32CM = _cardboard(0.32, taught=True)
BOX_22CM = _cardboard(0.22, taught=False)
TOMM_CONDITIONS = {
    "box_26cm": BOX_26CM,
    "box_32cm": BOX_32CM,
    "box_22cm": BOX_22CM,
    # taught cycles sizes within positions: seed % 6 -> 26@p0, 32@p0, 26@p1, 32@p1, 26@p2, 32@p2
    "taught": tuple(c for pair in zip(BOX_26CM, BOX_32CM, strict=True) for c in pair),
}


class TommRobot(SimRobot):
    name = "tomm"
    gym_id = "lerobot_hdpl/TommBoxLift-v0"
    scene_file = "tomm_scene.xml"
    state_names = tuple(
        f"{s}_{n}" for s in SIDES for n in ("hand_x", "hand_y", "hand_z", "force", "proximity")
    )
    action_names = tuple(f"{s}_hand_{a}" for s in SIDES for a in "xyz")
    episode_steps = EPISODE_STEPS
    outcome_names = ("success", "force_error", "fail")
    force_limit_n = FORCE_LIMIT_N
    left_contact_geoms = ("left_palm_pad",)
    right_contact_geoms = ("right_palm_pad",)
    hand_sites = ("left_hand_point", "right_hand_point")
    task_description = "Lift the cardboard box with both hands, hold it, and put it back where it was."
    conditions = TOMM_CONDITIONS
    supports_guarded_close = True
    supports_close_refinements = True

    def __init__(self, model: mujoco.MjModel):
        super().__init__(model)
        table = model.geom("table_top")
        table_top = float(model.body("table").pos[2] + table.pos[2] + table.size[2])
        pad = model.geom("left_palm_pad").size
        expected = (TABLE_TOP_Z, PAD_HALF_THICKNESS_M, PALM_HALF_HEIGHT_M)
        if not np.allclose((table_top, pad[2], pad[1]), expected, atol=1e-9):
            raise ValueError(
                "tomm.py constants (TABLE_TOP_Z, PAD_HALF_THICKNESS_M, PALM_HALF_HEIGHT_M) disagree with the MJCF"
            )
        self.chains = [
            IKChain.from_names(model, [f"{s}_{j}" for j in UR5_JOINTS], f"{s}_hand_point") for s in SIDES
        ]
        self.ik = DampedLeastSquaresIK(model, self.chains)
        self._actuators = [np.array([model.actuator(f"{s}_{j}").id for j in UR5_JOINTS]) for s in SIDES]
        sensor = {model.sensor(i).name: i for i in range(model.nsensor)}
        self._force_adr = np.array([model.sensor_adr[sensor[f"{s}_palm_force"]] for s in SIDES])
        self._prox_adr = np.array([model.sensor_adr[sensor[f"{s}_palm_proximity"]] for s in SIDES])
        self._hand_site = np.array([model.site(name).id for name in self.hand_sites])
        self._q = [q.copy() for q in HOME_JOINTS]
        self._targets = [q.copy() for q in HOME_JOINTS]

    @property
    def action_low(self) -> np.ndarray:
        return TOMM_ACTION_LOW.copy()

    @property
    def action_high(self) -> np.ndarray:
        return TOMM_ACTION_HIGH.copy()

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> np.ndarray:
        self._q = [q.copy() for q in HOME_JOINTS]
        self._targets = [q.copy() for q in HOME_JOINTS]
        for chain, q, act in zip(self.chains, self._q, self._actuators, strict=True):
            data.qpos[chain.qpos_adr] = q
            data.ctrl[act] = q
        return np.concatenate(self.ik.forward(self._q))

    def apply_command(self, data: mujoco.MjData, command: np.ndarray) -> None:
        self._q = self.ik.solve(self._q, [command[:3], command[3:]], list(HAND_ROTATIONS), IK_ITERATIONS_PER_TICK)
        max_step = UR5_JOINT_SPEED_RAD_S * LOW_LEVEL_TICK_S
        for k, act in enumerate(self._actuators):
            dq = self._q[k] - self._targets[k]
            # Scale the whole joint step (not each joint) so the hand keeps to its path when limited.
            self._targets[k] = self._targets[k] + dq * min(1.0, max_step / max(float(np.abs(dq).max()), 1e-12))
            data.ctrl[act] = self._targets[k]

    def read_state(self, data: mujoco.MjData) -> np.ndarray:
        out = np.empty(10, dtype=np.float32)
        raw = data.sensordata[self._prox_adr]
        prox = np.clip(raw - PAD_HALF_THICKNESS_M, 0.0, PROXIMITY_RANGE_M)
        prox[raw < 0] = PROXIMITY_RANGE_M  # no surface along the ray
        for k in (0, 1):
            out[5 * k : 5 * k + 3] = data.site_xpos[self._hand_site[k]]
            out[5 * k + 3] = data.sensordata[self._force_adr[k]]
            out[5 * k + 4] = prox[k]
        return out

    def hand_forces(self, data: mujoco.MjData) -> np.ndarray:
        return data.sensordata[self._force_adr].copy()

    def commanded_hand_points(self, command: np.ndarray) -> np.ndarray:
        return np.asarray(command, dtype=np.float64).reshape(2, 3).copy()  # TOMM is commanded by its hand points

    def make_expert(self, env: BoxLiftEnv, rng: np.random.Generator) -> Expert:
        return TommExpert(env, rng)


class TommExpert(Expert):
    """Teleoperator-like demonstration from the true box pose: each hand reaches its own side on its
    own path and timing, both squeeze, lift in sync, hold, put back, release and retract.

    Variety by seed: start delay, per-arm reach duration and via point, approach clearance, grasp
    height and fore-aft offset, squeeze depth, lift height and speed, hold time, hand tremor.
    """

    SQUEEZE_DEPTH_M = (0.014, 0.024)
    """Hand target this far inside the box side: the palm pad (500 N/m) presses with about 7-12 N."""
    LIFT_HEIGHT_M = (0.08, 0.15)
    CLEARANCE_M = (0.05, 0.08)
    PUT_DOWN_ABOVE_M = 0.003
    """Put the box down to this far above its start height, so it lands rather than being pressed."""
    TREMOR_STD_M = 0.0015
    TREMOR_CORRELATION = 0.8
    """Hand tremor of a teleoperator: AR(1) noise per coordinate, std TREMOR_STD_M, step correlation."""

    GUARDED_PRE_GRASP_HALF_GAP_M = (0.26, 0.28)
    """With `guarded_close`: each hand waits this far from the table's midline before it closes,
    clear of the outer face of every box at every position (32 cm 5 cm off centre: 21 cm)."""
    GUARDED_PRE_GRASP_X_M = 0.57
    """With `guarded_close`: the hands' fore-aft position, the middle of the boxes' (0.54-0.60 m),
    where the palms meet the 20 cm deep side faces at every position."""
    GUARDED_CLOSE_SPEED_M = (0.008, 0.012)
    """With `guarded_close`: each hand's closing speed per control step, one draw per episode."""
    CLOSE_PAUSE_AT = (0.2, 0.8)
    """With `close_hesitation_steps`: where along its close each hand stops, as a fraction of the way."""
    SQUEEZE_FORCE_GAIN = 1.0
    """With `squeeze_by_force`: how much of the palm's force shortfall each command makes up; at 1
    the hand presses by the shortfall over the pad's spring, all of it in one step (the hand keeps
    to its command within a step here, and 0.5 followed the plan's force less closely)."""
    SQUEEZE_FORCE_STEP_M = 0.012
    """With `squeeze_by_force`: the most a command presses in or backs off along the palm normal,
    the guarded close's fastest speed."""
    SQUEEZE_OVERPRESSES = 4
    """With `squeeze_overpress_m`: how many times both hands are pushed past their squeeze, at steps drawn on their own."""
    SQUEEZE_OVERPRESS_STEPS = (1, 3)
    """With `squeeze_overpress_m`: how many control steps one over-press lasts (inclusive)."""
    SQUEEZE_OVERPRESS_DEPTH = (0.5, 1.0)
    """With `squeeze_overpress_m`: how deep one over-press goes, as a fraction of the deepest."""

    def __init__(self, env: BoxLiftEnv, rng: np.random.Generator):
        self._squeeze_sensed_by = None  # with squeeze_by_force: the env whose palm forces the squeeze follows
        if env.guarded_close:
            self._plan_guarded_close(env, rng)
            if env.squeeze_by_force:
                self._squeeze_sensed_by = env
        else:
            self._plan(env, rng)
        rho = self.TREMOR_CORRELATION
        noise = rng.normal(0.0, self.TREMOR_STD_M * np.sqrt(1 - rho**2), (EPISODE_STEPS + 2, 6))
        for t in range(1, len(noise)):
            noise[t] += rho * noise[t - 1]
        noise[0] = 0.0
        self.tremor = noise
        self._overpresses = None
        if self._squeeze_sensed_by is not None and env.squeeze_overpress_m:  # drawn last, only then
            self._overpresses = self._plan_overpresses(env.squeeze_overpress_m, rng)

    def _plan_overpresses(self, deepest_m: float, rng: np.random.Generator) -> np.ndarray:
        """Per step, both hands' over-press offsets (`overpress`): `SQUEEZE_OVERPRESSES` times within
        the squeeze window both hands are pushed along their palm normals into the box together, as a
        squeeze too hard (one hand alone shoves the box toward the other rather than pressing it),
        each time for `SQUEEZE_OVERPRESS_STEPS` steps and each hand part of `deepest_m` deep."""
        offsets = np.zeros((EPISODE_STEPS + 2, 6))
        first, last = int(np.ceil(self._squeeze_window[0])), int(np.floor(self._squeeze_window[1]))
        low, high = self.SQUEEZE_OVERPRESS_STEPS
        for _ in range(self.SQUEEZE_OVERPRESSES):
            start, steps = int(rng.integers(first, last)), int(rng.integers(low, high + 1))
            for k, out in enumerate(self._palm_normals):
                depth = deepest_m * rng.uniform(*self.SQUEEZE_OVERPRESS_DEPTH)
                offsets[start : min(start + steps, last), 3 * k : 3 * k + 3] = -out * depth
        return offsets

    def overpress(self, step: int) -> np.ndarray:
        """With `BoxLiftEnv.squeeze_overpress_m`: how far past its command each hand is pushed at
        `step`, in the command sent only (see `BoxLiftEnv.expert_overpress`); zeros otherwise."""
        if self._overpresses is None:
            return np.zeros(6)
        return self._overpresses[min(step, len(self._overpresses) - 1)]

    @staticmethod
    def _frame(env: BoxLiftEnv) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The box's start position, its local +y in the world, and both hands' home positions."""
        yaw = np.radians(env.condition.yaw_deg)
        lateral = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
        return env.box_start_pos, lateral, np.concatenate(env.robot.ik.forward(HOME_JOINTS))

    @staticmethod
    def _after_the_squeeze(t_squeezed: float, u) -> tuple[float, ...]:
        """The steps the lift ends, the hold ends, the box is down, settled, let go and the hands home."""
        t_lifted = t_squeezed + u(15, 21)
        t_hold = t_lifted + u(8, 14)
        t_down = t_hold + u(15, 21)
        t_settle = t_down + u(3, 6)
        t_release = t_settle + u(8, 11)
        t_retract = min(t_release + u(18, 26), EPISODE_STEPS - 2)
        return t_lifted, t_hold, t_down, t_settle, t_release, t_retract

    def _lift_and_release(self, env: BoxLiftEnv, squeeze, pre, out, depth: float, lift: float) -> list[np.ndarray]:
        """Lifted, held, down, eased (or down again) and released poses of one hand, from its squeeze."""
        lifted = squeeze + np.array([0.0, 0.0, lift])
        down = squeeze + np.array([0.0, 0.0, self.PUT_DOWN_ABOVE_M])
        # eased: the firm squeeze relaxes on the set-down box (see BoxLiftEnv's ease_grip)
        eased = down + out * (depth - env.eased_grip_depth_m) if env.ease_grip else down
        released = pre + np.array([0.0, 0.0, self.PUT_DOWN_ABOVE_M])
        return [lifted, lifted, down, eased, released]

    def _plan(self, env: BoxLiftEnv, rng: np.random.Generator) -> None:
        u = rng.uniform
        c = env.condition
        box, lateral, start = self._frame(env)
        grasp_z = box[2] + u(-0.015, 0.015)
        fore_aft = u(-0.02, 0.02)
        depth = u(*(env.squeeze_depth_m or self.SQUEEZE_DEPTH_M))
        lift = u(*self.LIFT_HEIGHT_M)
        t_reach0 = u(3, 10)
        plans = []  # per side: the poses and reach timing of its own path
        for k, sign in enumerate(SIDE_SIGNS):
            face = box + sign * lateral * c.width_m / 2.0 + np.array([fore_aft + u(-0.01, 0.01), 0.0, 0.0])
            face[2] = grasp_z
            out = sign * lateral
            clearance = u(*self.CLEARANCE_M)
            pre = face + out * clearance
            home = start[3 * k : 3 * k + 3]
            via = 0.5 * (home + pre) + np.array([0.0, 0.0, u(0.02, 0.08)]) + out * u(0.0, 0.04)
            t_start = t_reach0 + u(0, 4)
            t_pre = t_start + u(24, 34)
            plans.append((home, via, pre, face, out, t_start, t_pre))
        t_contact = max(p[6] for p in plans) + u(8, 13)  # both palms arrive together-ish
        t_squeezed = t_contact + u(4, 8)
        after = self._after_the_squeeze(t_squeezed, u)
        keyframes = []  # per side: one KeyframeTrajectory; lift, hold and put-down share their times
        for home, via, pre, face, out, t_start, t_pre in plans:
            squeeze = face - out * depth
            t_via = 0.5 * (t_start + t_pre)
            steps = [0, t_start, t_via, t_pre, t_contact, t_squeezed, *after]
            released = self._lift_and_release(env, squeeze, pre, out, depth, lift)
            values = [home, home, via, pre, squeeze, squeeze, *released, end_pose(released[-1], home, env.stay_after_release)]
            keyframes.append(KeyframeTrajectory(steps, values))
        self.trajectories = keyframes
        self.phase_steps = plan_phase_steps(keyframes[0])  # both hands share the times from contact on
        self.squeeze_depth_m = depth
        self.lift_height_m = lift

    def _plan_guarded_close(self, env: BoxLiftEnv, rng: np.random.Generator) -> None:
        """A reach that does not depend on the box, then a guarded close (`BoxLiftEnv.guarded_close`).

        Each hand goes to a pre-grasp pose fixed on the table (`GUARDED_PRE_GRASP_*`), then closes
        along its palm normal at a steady speed and stops where its palm meets the box face, where
        the proximity sensor reads zero, as a teleoperator closing by feel would (the stop is
        planned from the box's true pose, which puts it exactly there). The first hand
        there waits, touching, for the other; then both squeeze, lift, hold, put back and let go as
        in `_plan`. Nothing before the touch depends on where the box stands or how wide it is, and
        the close ends at the touch, not at a time, so a policy can learn it from the palm's
        proximity and force.

        With `BoxLiftEnv.close_hesitation_steps` H > 0 each hand also waits up to H steps at its
        pre-grasp pose before it closes and stops for up to H steps part-way through the close
        (`CLOSE_PAUSE_AT`), every pause drawn on its own: the hands start, stop and arrive out of
        step, and the first one there waits at its face.
        """
        u = rng.uniform
        c = env.condition
        box, lateral, start = self._frame(env)
        grasp_z = box[2] + u(-0.015, 0.015)
        x = self.GUARDED_PRE_GRASP_X_M + u(-0.02, 0.02)
        depth = u(*(env.squeeze_depth_m or self.SQUEEZE_DEPTH_M))
        lift = u(*self.LIFT_HEIGHT_M)
        speed = u(*self.GUARDED_CLOSE_SPEED_M)
        t_reach0 = u(3, 10)
        plans = []  # per side: the poses and timing of its own reach and close
        for k, sign in enumerate(SIDE_SIGNS):
            out = sign * lateral
            pre = np.array([x + u(-0.01, 0.01), 0.0, grasp_z]) + out * u(*self.GUARDED_PRE_GRASP_HALF_GAP_M)
            face_point = box + out * c.width_m / 2.0
            gap = float(np.dot(pre - face_point, out))  # along the palm normal, pre-grasp to the face
            if gap <= 0:
                raise ValueError(f"guarded close: the {SIDES[k]} pre-grasp pose is inside the box ({gap:+.3f} m)")
            touch = pre - out * gap
            home = start[3 * k : 3 * k + 3]
            via = 0.5 * (home + pre) + np.array([0.0, 0.0, u(0.02, 0.08)])
            t_start = t_reach0 + u(0, 4)
            t_pre = t_start + u(20, 28)
            t_close = t_pre + u(1, 3)
            close_steps, close_values = [t_close, t_close + gap / speed], [pre, touch]
            if env.close_hesitation_steps:  # drawn only then: the episodes recorded without it stay as they were
                close_steps, close_values = self._hesitant_close(t_close, gap / speed, pre, touch, u,
                                                                 env.close_hesitation_steps)
            plans.append((home, via, pre, touch, out, t_start, t_pre, close_steps, close_values))
        t_touches = [close_steps[-1] for *_, close_steps, _ in plans]
        t_contact = max(t_touches) + u(2, 4)  # both palms on their faces, still
        t_pressed = t_contact + u(3, 5)
        t_squeezed = t_pressed + u(3, 6)
        after = self._after_the_squeeze(t_squeezed, u)
        t_lifted, t_hold, _, t_settle, t_release, _ = after
        if t_release > EPISODE_STEPS - 4:
            raise ValueError(f"guarded close: the plan lets go at step {t_release:.0f} of {EPISODE_STEPS}")
        keyframes = []
        for home, via, pre, touch, out, t_start, t_pre, close_steps, close_values in plans:
            squeeze = touch - out * depth
            steps = [0, t_start, 0.5 * (t_start + t_pre), t_pre, *close_steps, t_contact, t_pressed,
                     t_squeezed, *after]
            released = self._lift_and_release(env, squeeze, pre, out, depth, lift)
            values = [home, home, via, pre, *close_values, touch, squeeze, squeeze,
                      *released, end_pose(released[-1], home, env.stay_after_release)]
            # from keyframe 4 on, the close at a steady speed (a pause is held either way)
            close = tuple(range(4, 4 + len(close_steps) - 1))
            keyframes.append(KeyframeTrajectory(steps, values, linear_segments=close))
        self.trajectories = keyframes
        self._palm_normals = [out for *_, out, _, _, _, _ in plans]
        self._touches = [touch for _, _, _, touch, *_ in plans]
        self._squeeze_window = (t_contact, t_settle)
        self.phase_steps = {"contact": t_pressed, "lift": t_squeezed, "hold": t_lifted, "put_down": t_hold,
                            "release": t_settle, "retract": t_release}
        self.squeeze_depth_m = depth
        self.lift_height_m = lift

    @classmethod
    def _hesitant_close(cls, t_close: float, duration: float, pre: np.ndarray, touch: np.ndarray, u,
                        hesitation: float) -> tuple[list[float], list[np.ndarray]]:
        """The close's keyframes with a wait before it and a stop part-way: pre, pre, stopped,
        stopped, touch (the same speed as without them, only later)."""
        wait, stop, at = u(0, hesitation), u(0, hesitation), u(*cls.CLOSE_PAUSE_AT)
        t_go = t_close + wait
        t_stopped = t_go + at * duration
        stopped = pre + (touch - pre) * at
        return [t_close, t_go, t_stopped, t_stopped + stop, t_go + stop + duration], [pre, pre, stopped, stopped, touch]

    def action(self, step: int) -> np.ndarray:
        # The command for step `step` is where the hand should be one period later.
        tremor = self.tremor[min(step + 1, len(self.tremor) - 1)]
        planned = [traj(step + 1) for traj in self.trajectories]
        if self._squeeze_sensed_by is not None and self._squeeze_window[0] <= step < self._squeeze_window[1]:
            planned = self._squeeze_to_force(planned)
        return np.concatenate(planned) + tremor

    def _squeeze_to_force(self, planned: list[np.ndarray]) -> list[np.ndarray]:
        """`squeeze_by_force`: each hand's command along its palm normal moves the hand from where it
        is now by part of its palm's force shortfall (`SQUEEZE_FORCE_GAIN`), the force the plan's
        depth past the touch would give on the pad's spring, so the press ends at a felt force,
        not at a place; across the normal (fore-aft, up-down) the plan stands."""
        env = self._squeeze_sensed_by
        state = env.robot.read_state(env.data)  # what the policy observes at this step
        squeezed = []
        for k, (command, out, touch) in enumerate(zip(planned, self._palm_normals, self._touches, strict=True)):
            hand, force = state[5 * k : 5 * k + 3].astype(np.float64), float(state[5 * k + 3])
            wanted_n = PALM_PAD_STIFFNESS_N_M * max(float(np.dot(touch - command, out)), 0.0)
            press = np.clip(self.SQUEEZE_FORCE_GAIN * (wanted_n - force) / PALM_PAD_STIFFNESS_N_M,
                            -self.SQUEEZE_FORCE_STEP_M, self.SQUEEZE_FORCE_STEP_M)
            along = float(np.dot(hand, out)) - press  # pressing is toward the box: against `out`
            squeezed.append(command + out * (along - float(np.dot(command, out))))
        return squeezed


class TommBoxLiftEnv(BoxLiftEnv):
    """Gymnasium env `lerobot_hdpl/TommBoxLift-v0` (see BoxLiftEnv for the contract)."""

    robot_cls = TommRobot

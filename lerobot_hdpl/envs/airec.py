"""The simulated AIREC and its box-lifting conditions (paper section V, Table II).

Robot (assets/airec.xml): a dual-arm humanoid upper body, two 7-DoF arms on joint position servos,
open hands whose index and middle fingers give on passive springs and whose fingertip pads each
carry 2x2 touch taxels, a head camera over the table.

Commands: 6 arm joint targets per side (`left_joint_1..6`, `right_joint_1..6`, radians), as the
paper records them: shoulder pitch, shoulder roll, elbow, forearm rotation, wrist flexion, wrist
deviation. Joint 7, the redundant upper-arm rotation, is held at 0 (assets/airec.xml). The right
arm's axes mirror the left's, so equal values give mirror-image poses and both arms share ranges.
Clamping rule: every target is clipped to its joint's range (`action_low` / `action_high`, the
MJCF joint ranges), so an out-of-range target drives the joint to the nearest limit and holds it.

State (28): per side, the 6 measured joint angles, then the index fingertip's 4 taxels and the
middle fingertip's 4 taxels (newtons of normal force on each quarter of the pad: 1 proximal / away
from the thumb, 2 proximal / thumb side, 3 distal / away from the thumb, 4 distal / thumb side).

Conditions: the four taught objects at three table positions each, and the untaught fabric box
40.6 cm turned 90 degrees. The paper gives only the widths; the other dimensions, the masses,
friction coefficients and compliances are ours, chosen so the objects differ the way their
materials do (fabric: soft, grippy, light; cardboard: heavier, medium friction; plastic: stiff and
slippery).

Expert: Cartesian palm keyframes (reach above-outside each side, descend, squeeze, lift, hold, put
back, release, retract) timed by minimum-jerk profiles, turned into joint targets by the shared
damped-least-squares IK (envs/ik.py) with a fixed hand orientation (palm towards the box, fingers
forward and slightly down, a little toe-in so the fingertip pads touch first). With the env's
`guarded_close` the pads instead go to a pre-grasp pose fixed on the table and close at a steady
speed until they touch the face, the first hand there waiting for the other (`_plan_guarded_close`).
"""

from __future__ import annotations

from typing import ClassVar

import mujoco
import numpy as np

from lerobot_hdpl.envs.box_lift import BoxLiftEnv
from lerobot_hdpl.envs.description import SIDES, BoxCondition, Expert, SimRobot, squeeze_axis_of
from lerobot_hdpl.envs.expert import EASED_GRIP_DEPTH_M, KeyframeTrajectory, end_pose, minimum_jerk, plan_phase_steps
from lerobot_hdpl.envs.ik import DampedLeastSquaresIK, IKChain

ARM_JOINTS = 6
"""Joints commanded and recorded per arm (the paper's 6-DoF q_t); joint 7 is held."""
HELD_JOINT = 7
"""The upper-arm rotation; holding it leaves 3 positioning joints and a spherical wrist."""
HELD_JOINT_TARGET_RAD = 0.0
FINGERS = ("index", "middle")
TAXELS = 4

STATE_NAMES = tuple(
    f"{side}_{name}"
    for side in SIDES
    for name in (
        [f"joint_{i}" for i in range(1, ARM_JOINTS + 1)]
        + [f"{finger}_force_{i}" for finger in FINGERS for i in range(1, TAXELS + 1)]
    )
)
ACTION_NAMES = tuple(f"{side}_joint_{i}" for side in SIDES for i in range(1, ARM_JOINTS + 1))

HOME_Q = np.array([-0.5, 0.5, -1.4, 0.0, 0.0, 0.0])
"""Start / end pose of each arm (joints 1..6): elbows bent and out, hands raised in front of the
shoulders, fingertips up, clear of every box (palms at |y| = 0.35 m, 1.02 m high). Equal for
both arms (mirrored axes)."""

EPISODE_STEPS = 151
"""15.1 s at 10 Hz (paper section V-A)."""
CONTROL_PERIOD_S = 0.1

PAD_REACH_M = 0.105
"""Distance from the palm site to the fingertip pads' centre along the fingers."""
PAD_SURFACE_FROM_PALM_SITE_M = 0.006
"""The pads' surface stands this far proud of the palm surface (where the palm site is)."""


# ---------------------------------------------------------------------------------------------
# Conditions (paper Table II). Positions: box centre (x, y) on the table, metres. The rotated
# untaught box is 40.6 cm long away from the robot, so all objects stand a little further out
# than the table's front edge (x = 0.30) requires for the taught ones.
POSITIONS = ((0.52, -0.05), (0.54, 0.0), (0.52, 0.05))
"""The three table positions: right of centre, centre and farther, left of centre."""

_OBJECTS = {
    "fabric": dict(
        object="fabric_box_33.2cm",
        width_m=0.332,
        depth_m=0.25,
        height_m=0.20,
        mass_kg=0.30,
        friction=0.9,
        rgba=(0.58, 0.52, 0.44, 1.0),
        solref=(0.03, 1.0),
    ),
    "cardboard": dict(
        object="cardboard_box_36.2cm",
        width_m=0.362,
        depth_m=0.26,
        height_m=0.20,
        mass_kg=0.55,
        friction=0.6,
        rgba=(0.72, 0.55, 0.36, 1.0),
        solref=(0.012, 1.0),
    ),
    "blue": dict(
        object="blue_plastic_box_34.8cm",
        width_m=0.348,
        depth_m=0.24,
        height_m=0.18,
        mass_kg=0.45,
        friction=0.45,
        rgba=(0.15, 0.30, 0.75, 1.0),
        solref=(0.006, 1.0),
    ),
    "white": dict(
        object="white_plastic_box_34.8cm",
        width_m=0.348,
        depth_m=0.26,
        height_m=0.15,
        mass_kg=0.35,
        friction=0.45,
        rgba=(0.92, 0.92, 0.90, 1.0),
        solref=(0.006, 1.0),
    ),
    # Untaught: a larger fabric box turned 90 degrees, so its 40.6 cm side points away from the
    # robot and the hands squeeze across its 33 cm depth.
    "untrained": dict(
        object="fabric_box_40.6cm_rotated",
        width_m=0.406,
        depth_m=0.33,
        height_m=0.22,
        mass_kg=0.40,
        friction=0.9,
        rgba=(0.50, 0.46, 0.52, 1.0),
        solref=(0.03, 1.0),
        yaw_deg=90.0,
        taught=False,
    ),
}
"""Object -> BoxCondition fields. width_m is the paper's size (box-local y); solref's time
constant is the compliance (fabric soft, plastic stiff); friction is the box surface's (the hand
pads have less, and MuJoCo takes the larger of the two)."""
TAUGHT_OBJECTS = ("fabric", "cardboard", "blue", "white")


def _object_conditions(name: str) -> tuple[BoxCondition, ...]:
    return tuple(
        BoxCondition(position=position, position_index=i, **_OBJECTS[name]) for i, position in enumerate(POSITIONS)
    )


CONDITIONS: dict[str, tuple[BoxCondition, ...]] = {name: _object_conditions(name) for name in _OBJECTS}
CONDITIONS["taught"] = tuple(c for name in TAUGHT_OBJECTS for c in CONDITIONS[name])
"""`--env.task` name -> conditions: one per object (3 positions each), `taught` cycles the 12."""


def squeeze_axis(condition: BoxCondition) -> tuple[np.ndarray, float]:
    """The horizontal unit vector from the box centre to the face the left hand squeezes, and the
    box's half extent along it, for the box standing at the condition's yaw (`squeeze_axis_of`)."""
    yaw = np.radians(condition.yaw_deg)
    c, s = np.cos(yaw), np.sin(yaw)
    return squeeze_axis_of(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]), condition)


def hand_rotation(side: str, squeeze_dir: np.ndarray, pitch_rad: float, toe_in_rad: float) -> np.ndarray:
    """World orientation (3x3) of `side`'s hand frame for the squeeze: palm facing the box across
    `squeeze_dir` (unit, horizontal, box centre -> left face), fingers forward tilted down by
    `pitch_rad`, fingertips turned `toe_in_rad` towards the box.

    Hand frame (assets/airec.xml): fingers along -z, thumb along +x, palm normal -y (left hand) /
    +y (right hand); so in the squeeze pose the frame's y axis is `squeeze_dir` for both hands."""
    y_axis = np.asarray(squeeze_dir, dtype=np.float64)
    forward = np.array([y_axis[1], -y_axis[0], 0.0])
    fingers = np.cos(pitch_rad) * forward + np.array([0.0, 0.0, -np.sin(pitch_rad)])
    z_axis = -fingers
    x_axis = np.cross(y_axis, z_axis)
    rot = np.stack([x_axis, y_axis, z_axis], axis=1)
    # toe-in about the vertical: the left hand's fingertips turn towards -y, the right's towards +y
    turn = -toe_in_rad if side == "left" else toe_in_rad
    c, s = np.cos(turn), np.sin(turn)
    yaw = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return yaw @ rot


def _slerp(q0: np.ndarray, q1: np.ndarray, alpha: float) -> np.ndarray:
    """Spherical interpolation between unit quaternions (shortest path)."""
    dot = float(np.dot(q0, q1))
    if dot < 0.0:
        q1, dot = -q1, -dot
    if dot > 0.9995:
        q = q0 + alpha * (q1 - q0)
        return q / np.linalg.norm(q)
    theta = np.arccos(dot)
    return (np.sin((1.0 - alpha) * theta) * q0 + np.sin(alpha * theta) * q1) / np.sin(theta)


class OrientationKeyframes:
    """Hand orientation through (step, 3x3) keyframes, minimum-jerk slerp between them."""

    def __init__(self, steps: list[float], rotations: list[np.ndarray]):
        self.steps = np.asarray(steps, dtype=np.float64)
        self.quats = []
        for rot in rotations:
            quat = np.empty(4)
            mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rot, dtype=np.float64).reshape(-1))
            self.quats.append(quat)

    def __call__(self, step: float) -> np.ndarray:
        k = int(np.clip(np.searchsorted(self.steps, step, side="right") - 1, 0, len(self.steps) - 1))
        if k == len(self.steps) - 1:
            quat = self.quats[-1]
        else:
            t0, t1 = self.steps[k], self.steps[k + 1]
            alpha = float(minimum_jerk((step - t0) / (t1 - t0))) if t1 > t0 else 1.0
            quat = _slerp(self.quats[k], self.quats[k + 1], alpha)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        return rot.reshape(3, 3)


class AirecExpert(Expert):
    """Scripted lead-through demonstrator for one episode (privileged box pose and size).

    Variety drawn from the reset seed, like a person teaching by lead-through: start delay, each
    arm's reach timing and via-point height, the pads' grasp point on the face, squeeze depth,
    lift height, hold and put-back timing, wrist pitch and toe-in."""

    # Ranges of the per-episode draws (uniform); seconds, metres, radians
    START_DELAY_S = (0.3, 0.8)
    REACH_S = (2.0, 2.6)
    ARM_LAG_S = (0.0, 0.3)
    VIA_HEIGHT_M = (0.07, 0.13)
    STANDOFF_M = (0.06, 0.09)
    APPROACH_S = (1.0, 1.4)
    SQUEEZE_DEPTH_M = (0.020, 0.030)
    """How far past the box face the pads are commanded (the servo stiffness turns it into force)."""
    SETTLE_S = (0.3, 0.5)
    LIFT_M = (0.10, 0.15)
    LIFT_S = (1.5, 2.0)
    HOLD_S = (0.8, 1.5)
    PUT_S = (1.5, 2.0)
    RELEASE_S = (0.7, 1.0)
    RETRACT_S = (1.5, 2.0)
    GRASP_FORWARD_M = (-0.01, 0.03)
    GRASP_HEIGHT_M = (-0.015, 0.015)
    PITCH_RAD = (0.15, 0.35)
    TOE_IN_RAD = (0.05, 0.09)
    PUT_DOWN_ABOVE_M = 0.004
    """The hands stop this far above the start height when putting back, so the box lands softly."""
    IK_ITERATIONS_FIRST = 30
    IK_ITERATIONS = 6

    GUARDED_PRE_GRASP_HALF_GAP_M = (0.25, 0.27)
    """With `guarded_close`: each hand's pads wait this far from the table's midline before they
    close, clear of the outer face of every object at every position (cardboard 5 cm off centre: 23.1 cm)."""
    GUARDED_PRE_GRASP_X_M = (0.53, 0.56)
    """With `guarded_close`: the pads' fore-aft position, on the side faces of every object at every
    position (the nearest face edges: 0.40 and 0.64 m)."""
    GUARDED_GRASP_HEIGHT_M = (0.075, 0.095)
    """With `guarded_close`: the pads' height above the table top, on the faces of every object (the
    lowest, white, is 15 cm tall)."""
    GUARDED_REACH_S = (1.8, 2.4)
    GUARDED_CLOSE_SPEED_M = (0.008, 0.011)
    """With `guarded_close`: each hand's closing speed per control step, one draw per episode."""
    GUARDED_TOUCH_DEPTH_M = 0.002
    """With `guarded_close`: the close ends with the pads this far past the face, a light touch the
    taxels feel (at the face itself they read nothing, and AIREC has no proximity sensor)."""

    def __init__(self, robot: AirecRobot, condition: BoxCondition, box_start_pos: np.ndarray, rng: np.random.Generator,
                 ease_grip: bool = False, squeeze_depth_m: tuple[float, float] | None = None,
                 eased_grip_depth_m: float = EASED_GRIP_DEPTH_M, guarded_close: bool = False,
                 table_top_z: float | None = None, stay_after_release: bool = False):
        self.robot = robot
        self.stay_after_release = stay_after_release  # the opened hands stay beside the box (BoxLiftEnv's)
        if guarded_close:
            if table_top_z is None:
                raise ValueError("guarded close: the pre-grasp height is set from the table top; pass table_top_z")
            self._plan_guarded_close(condition, box_start_pos, rng, ease_grip, squeeze_depth_m, eased_grip_depth_m,
                                     table_top_z)
        else:
            self._plan(condition, box_start_pos, rng, ease_grip, squeeze_depth_m, eased_grip_depth_m)
        self._q = [HOME_Q.copy(), HOME_Q.copy()]
        self._actions: list[np.ndarray] = []

    def _grasp_frame(self, condition: BoxCondition, box_start_pos: np.ndarray, rng: np.random.Generator):
        """What both plans start from, drawn first and in this order: a uniform draw `u(bounds)`, the
        squeeze axis and half extent, the fingers' forward direction, the box centre, the wrist pitch
        and toe-in, and the fingers' direction."""

        def u(bounds):
            return float(rng.uniform(*bounds))

        axis, half = squeeze_axis(condition)
        forward = np.array([axis[1], -axis[0], 0.0])
        centre = np.asarray(box_start_pos, dtype=np.float64)
        pitch, toe_in = u(self.PITCH_RAD), u(self.TOE_IN_RAD)
        fingers = np.cos(pitch) * forward + np.array([0.0, 0.0, -np.sin(pitch)])
        return u, axis, half, forward, centre, pitch, toe_in, fingers

    def _plan(self, condition: BoxCondition, box_start_pos: np.ndarray, rng: np.random.Generator, ease_grip: bool,
              squeeze_depth_m: tuple[float, float] | None, eased_grip_depth_m: float) -> None:
        """Keyframes timed by the clock: both hands reach a standoff outside their faces, then close
        in together and squeeze at one shared step."""
        robot = self.robot
        u, axis, half, forward, centre, pitch, toe_in, fingers = self._grasp_frame(condition, box_start_pos, rng)
        pad_point = centre + u(self.GRASP_FORWARD_M) * forward + np.array([0.0, 0.0, u(self.GRASP_HEIGHT_M)])
        squeeze = u(squeeze_depth_m or self.SQUEEZE_DEPTH_M)
        standoff = u(self.STANDOFF_M)
        lift = u(self.LIFT_M)
        self.squeeze_depth_m, self.lift_height_m = squeeze, lift

        t_start = u(self.START_DELAY_S)
        t_reach = u(self.REACH_S)
        t_contact = t_start + t_reach + self.ARM_LAG_S[1] + u(self.APPROACH_S)
        t_squeezed = t_contact + u(self.SETTLE_S)
        t_lifted = t_squeezed + u(self.LIFT_S)
        t_hold = t_lifted + u(self.HOLD_S)
        t_put = t_hold + u(self.PUT_S)
        t_rest = t_put + u(self.SETTLE_S)
        t_open = t_rest + u(self.RELEASE_S)
        t_home = t_open + u(self.RETRACT_S)

        self.trajectories: list[KeyframeTrajectory] = []
        self.orientations: list[OrientationKeyframes] = []
        home_positions, home_rotations = robot.home_palm_poses()
        for k, side in enumerate(SIDES):
            outward = axis if side == "left" else -axis

            def palm_at(outside_m: float, dz: float, outward=outward) -> np.ndarray:
                """Palm-site target putting the pad surface `outside_m` outside the face (negative:
                pressed in), `dz` above the start height."""
                pad_surface = pad_point + outward * (half + outside_m) + np.array([0.0, 0.0, dz])
                return pad_surface - fingers * PAD_REACH_M + outward * PAD_SURFACE_FROM_PALM_SITE_M

            lag = u(self.ARM_LAG_S)
            via = u(self.VIA_HEIGHT_M)
            t_go = t_start + lag
            above = palm_at(standoff, via)
            mid = 0.5 * (home_positions[k] + above) + np.array([0.0, 0.0, 0.5 * via])
            keyframes = [
                (0.0, home_positions[k]),
                (t_go, home_positions[k]),
                (t_go + 0.5 * t_reach, mid),
                (t_go + t_reach, palm_at(standoff, 0.0)),
                (t_contact, palm_at(-squeeze, 0.0)),
                (t_squeezed, palm_at(-squeeze, 0.0)),
                (t_lifted, palm_at(-squeeze, lift)),
                (t_hold, palm_at(-squeeze, lift)),
                (t_put, palm_at(-squeeze, self.PUT_DOWN_ABOVE_M)),
                # eased: the firm squeeze relaxes on the set-down box (see BoxLiftEnv's ease_grip)
                (t_rest, palm_at(-eased_grip_depth_m if ease_grip else -squeeze, self.PUT_DOWN_ABOVE_M)),
                (t_open, palm_at(standoff, self.PUT_DOWN_ABOVE_M + 0.01)),
            ]
            keyframes.append((t_home, end_pose(keyframes[-1][1], home_positions[k], self.stay_after_release)))
            steps = [t / CONTROL_PERIOD_S for t, _ in keyframes]
            self.trajectories.append(KeyframeTrajectory(steps, [v for _, v in keyframes]))
            grasp = hand_rotation(side, axis, pitch, toe_in)
            # the hand turns from its home orientation to the grasp one during the reach, and back (unless it stays)
            self.orientations.append(
                OrientationKeyframes(
                    [0.0, steps[1], steps[3], steps[-2], steps[-1]],
                    [home_rotations[k], home_rotations[k], grasp, grasp,
                     end_pose(grasp, home_rotations[k], self.stay_after_release)],
                )
            )
        self.phase_steps = plan_phase_steps(self.trajectories[0])  # shared by both arms from contact on

    def _plan_guarded_close(self, condition: BoxCondition, box_start_pos: np.ndarray, rng: np.random.Generator,
                            ease_grip: bool, squeeze_depth_m: tuple[float, float] | None, eased_grip_depth_m: float,
                            table_top_z: float) -> None:
        """A reach that does not depend on the box, then a guarded close (`BoxLiftEnv.guarded_close`).

        Each hand's pads go to a pre-grasp pose fixed on the table (`GUARDED_*`), then close along
        the squeeze axis at a steady speed and stop on a light touch of the face
        (`GUARDED_TOUCH_DEPTH_M`), as a teleoperator closing by feel would (the stop is planned
        from the box's true pose). The first hand there waits, touching, for the other, so neither
        shoves the box across the table; then both squeeze, lift, hold, put back and let go as in
        `_plan`. Only the grasp's side-to-side stop depends on where the box stands and how wide it
        is, and the close ends at the touch, not at a time, so a policy can learn it from the taxels.
        """
        robot = self.robot
        u, axis, half, _, centre, pitch, toe_in, fingers = self._grasp_frame(condition, box_start_pos, rng)
        pad_line = np.array([u(self.GUARDED_PRE_GRASP_X_M), 0.0, table_top_z + u(self.GUARDED_GRASP_HEIGHT_M)])
        squeeze = u(squeeze_depth_m or self.SQUEEZE_DEPTH_M)
        speed = u(self.GUARDED_CLOSE_SPEED_M)
        lift = u(self.LIFT_M)
        self.squeeze_depth_m, self.lift_height_m = squeeze, lift
        t_start = u(self.START_DELAY_S)
        per_s = 1.0 / CONTROL_PERIOD_S  # control steps per second: the plan is kept in steps

        def palm_site(pad_surface: np.ndarray, outward: np.ndarray) -> np.ndarray:
            return pad_surface - fingers * PAD_REACH_M + outward * PAD_SURFACE_FROM_PALM_SITE_M

        home_positions, home_rotations = robot.home_palm_poses()
        plans = []  # per side: its own reach and close, in control steps
        for k, side in enumerate(SIDES):
            outward = axis if side == "left" else -axis
            pre_pad = pad_line + outward * u(self.GUARDED_PRE_GRASP_HALF_GAP_M)
            # along the squeeze axis: the face of the box, and how far the pads travel to touch it
            face = pad_line + outward * (float(np.dot(centre - pad_line, outward)) + half)
            clearance = float(np.dot(pre_pad - face, outward))
            if clearance <= 0:
                raise ValueError(f"guarded close: the {side} pre-grasp pose is inside the box ({clearance:+.3f} m)")
            t_go = (t_start + u(self.ARM_LAG_S)) * per_s
            via = u(self.VIA_HEIGHT_M)
            t_pre = t_go + u(self.GUARDED_REACH_S) * per_s
            t_close = t_pre + u((0.1, 0.3)) * per_s
            t_touch = t_close + (clearance + self.GUARDED_TOUCH_DEPTH_M) / speed
            pre = palm_site(pre_pad, outward)
            mid = 0.5 * (home_positions[k] + pre) + np.array([0.0, 0.0, 0.5 * via])
            plans.append((side, outward, face, pre_pad, pre, mid, t_go, t_pre, t_close, t_touch))
        t_contact = max(p[-1] for p in plans) + u((0.2, 0.4)) * per_s  # both hands touching, still
        t_pressed = t_contact + u((0.3, 0.5)) * per_s
        t_squeezed = t_pressed + u(self.SETTLE_S) * per_s
        t_lifted = t_squeezed + u(self.LIFT_S) * per_s
        t_hold = t_lifted + u(self.HOLD_S) * per_s
        t_put = t_hold + u(self.PUT_S) * per_s
        t_rest = t_put + u(self.SETTLE_S) * per_s
        t_open = t_rest + u(self.RELEASE_S) * per_s
        t_home = min(t_open + u(self.RETRACT_S) * per_s, EPISODE_STEPS - 2)
        if t_open > EPISODE_STEPS - 4:
            raise ValueError(f"guarded close: the plan lets go at step {t_open:.0f} of {EPISODE_STEPS}")

        self.trajectories, self.orientations = [], []
        for k, (side, outward, face, pre_pad, pre, mid, t_go, t_pre, t_close, t_touch) in enumerate(plans):

            def at(outside_m: float, dz: float, face=face, outward=outward) -> np.ndarray:
                """Palm-site target with the pads `outside_m` outside the face (negative: pressed in)."""
                return palm_site(face + outward * outside_m + np.array([0.0, 0.0, dz]), outward)

            touch = at(-self.GUARDED_TOUCH_DEPTH_M, 0.0)
            keyframes = [
                (0.0, home_positions[k]),
                (t_go, home_positions[k]),
                (0.5 * (t_go + t_pre), mid),
                (t_pre, pre),
                (t_close, pre),
                (t_touch, touch),  # the close, at a steady speed
                (t_contact, touch),
                (t_pressed, at(-squeeze, 0.0)),
                (t_squeezed, at(-squeeze, 0.0)),
                (t_lifted, at(-squeeze, lift)),
                (t_hold, at(-squeeze, lift)),
                (t_put, at(-squeeze, self.PUT_DOWN_ABOVE_M)),
                # eased: the firm squeeze relaxes on the set-down box (see BoxLiftEnv's ease_grip)
                (t_rest, at(-eased_grip_depth_m if ease_grip else -squeeze, self.PUT_DOWN_ABOVE_M)),
                (t_open, palm_site(pre_pad + np.array([0.0, 0.0, self.PUT_DOWN_ABOVE_M + 0.01]), outward)),
            ]
            keyframes.append((t_home, end_pose(keyframes[-1][1], home_positions[k], self.stay_after_release)))
            steps = [t for t, _ in keyframes]
            self.trajectories.append(KeyframeTrajectory(steps, [v for _, v in keyframes], linear_segments=(4,)))
            grasp = hand_rotation(side, axis, pitch, toe_in)
            self.orientations.append(
                OrientationKeyframes(
                    [0.0, t_go, t_pre, t_open, t_home],
                    [home_rotations[k], home_rotations[k], grasp, grasp,
                     end_pose(grasp, home_rotations[k], self.stay_after_release)],
                )
            )
        self.phase_steps = {"contact": t_pressed, "lift": t_squeezed, "hold": t_lifted, "put_down": t_hold,
                            "release": t_rest, "retract": t_open}

    def _solve_next(self) -> None:
        # The command for step k is the pose to reach one period later, at step k + 1.
        step = len(self._actions) + 1
        positions = [traj(step) for traj in self.trajectories]
        rotations = [orientation(step) for orientation in self.orientations]
        iterations = self.IK_ITERATIONS_FIRST if not self._actions else self.IK_ITERATIONS
        self._q = self.robot.ik.solve(self._q, positions, rotations, iterations=iterations)
        self._actions.append(np.concatenate(self._q).astype(np.float32))

    def action(self, step: int) -> np.ndarray:
        step = int(min(max(step, 0), EPISODE_STEPS - 1))
        while len(self._actions) <= step:
            self._solve_next()
        return self._actions[step].copy()


class AirecRobot(SimRobot):
    """AIREC for BoxLiftEnv: joint-space commands, fingertip taxels, squeeze-lift conditions."""

    name: ClassVar[str] = "airec"
    gym_id: ClassVar[str] = "lerobot_hdpl/AirecBoxLift-v0"
    scene_file: ClassVar[str] = "airec_scene.xml"
    state_names: ClassVar[tuple[str, ...]] = STATE_NAMES
    action_names: ClassVar[tuple[str, ...]] = ACTION_NAMES
    episode_steps: ClassVar[int] = EPISODE_STEPS
    outcome_names: ClassVar[tuple[str, ...]] = ("success", "fall", "fail")
    force_limit_n: ClassVar[float | None] = None
    camera_name: ClassVar[str] = "head_camera"
    left_contact_geoms: ClassVar[tuple[str, ...]] = ("left_palm", "left_index_pad", "left_middle_pad")
    right_contact_geoms: ClassVar[tuple[str, ...]] = ("right_palm", "right_index_pad", "right_middle_pad")
    hand_sites: ClassVar[tuple[str, str]] = ("left_palm_site", "right_palm_site")
    task_description: ClassVar[str] = "Grasp the box with both hands, lift it, and put it back where it was."
    conditions: ClassVar[dict[str, tuple[BoxCondition, ...]]] = CONDITIONS
    default_task: ClassVar[str] = "taught"
    supports_guarded_close = True

    def __init__(self, model: mujoco.MjModel):
        super().__init__(model)
        self.arm_joints = {side: [f"{side}_joint_{i}" for i in range(1, ARM_JOINTS + 1)] for side in SIDES}
        joint_ids = [model.joint(n).id for side in SIDES for n in self.arm_joints[side]]
        self._qpos_adr = np.array([model.jnt_qposadr[j] for j in joint_ids])
        self._ctrl_adr = np.array([model.actuator(n).id for side in SIDES for n in self.arm_joints[side]])
        held = [f"{side}_joint_{HELD_JOINT}" for side in SIDES]
        self._held_qpos_adr = np.array([model.jnt_qposadr[model.joint(n).id] for n in held])
        self._held_ctrl_adr = np.array([model.actuator(n).id for n in held])
        self._low = model.jnt_range[joint_ids, 0].copy()
        self._high = model.jnt_range[joint_ids, 1].copy()
        self._taxel_adr = np.array(
            [
                model.sensor_adr[model.sensor(f"{side}_{finger}_force_{i}").id]
                for side in SIDES
                for finger in FINGERS
                for i in range(1, TAXELS + 1)
            ]
        )
        self.ik = DampedLeastSquaresIK(
            model, [IKChain.from_names(model, self.arm_joints[side], f"{side}_palm_site") for side in SIDES]
        )
        # Forward kinematics of commands in a data of its own: the demonstrator's IK plans in self.ik's.
        self._command_kinematics = mujoco.MjData(model)
        self._hand_site_ids = np.array([model.site(name).id for name in self.hand_sites])

    @property
    def action_low(self) -> np.ndarray:
        return self._low.copy()

    @property
    def action_high(self) -> np.ndarray:
        return self._high.copy()

    @staticmethod
    def home_command() -> np.ndarray:
        return np.concatenate([HOME_Q, HOME_Q])

    def home_palm_poses(self) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Palm-site positions and orientations (3x3) of both hands in the home pose."""
        positions = self.ik.forward([HOME_Q, HOME_Q])
        rotations = [self.ik.data.site_xmat[chain.site_id].reshape(3, 3).copy() for chain in self.ik.chains]
        return positions, rotations

    def reset(self, data: mujoco.MjData, rng: np.random.Generator) -> np.ndarray:
        command = self.home_command()
        data.qpos[self._qpos_adr] = command
        data.qpos[self._held_qpos_adr] = HELD_JOINT_TARGET_RAD
        self.apply_command(data, command)
        return command

    def apply_command(self, data: mujoco.MjData, command: np.ndarray) -> None:
        data.ctrl[self._ctrl_adr] = command
        data.ctrl[self._held_ctrl_adr] = HELD_JOINT_TARGET_RAD

    def read_state(self, data: mujoco.MjData) -> np.ndarray:
        q = data.qpos[self._qpos_adr]
        f = data.sensordata[self._taxel_adr]
        n_q, n_f = ARM_JOINTS, len(FINGERS) * TAXELS
        return np.concatenate([q[:n_q], f[:n_f], q[n_q:], f[n_f:]]).astype(np.float32)

    def hand_forces(self, data: mujoco.MjData) -> np.ndarray:
        """Sum of each hand's 8 fingertip taxels (newtons)."""
        return data.sensordata[self._taxel_adr].reshape(2, -1).sum(axis=1)

    def commanded_hand_points(self, command: np.ndarray) -> np.ndarray:
        data = self._command_kinematics
        data.qpos[self._qpos_adr] = command
        data.qpos[self._held_qpos_adr] = HELD_JOINT_TARGET_RAD
        mujoco.mj_kinematics(self.model, data)
        return data.site_xpos[self._hand_site_ids].copy()

    def make_expert(self, env: BoxLiftEnv, rng: np.random.Generator) -> Expert:
        return AirecExpert(self, env.condition, env.box_start_pos, rng, ease_grip=env.ease_grip,
                           squeeze_depth_m=env.squeeze_depth_m, eased_grip_depth_m=env.eased_grip_depth_m,
                           guarded_close=env.guarded_close, table_top_z=env.table_top_z,
                           stay_after_release=env.stay_after_release)


class AirecBoxLiftEnv(BoxLiftEnv):
    """Gymnasium env `lerobot_hdpl/AirecBoxLift-v0` (see BoxLiftEnv for the contract)."""

    robot_cls = AirecRobot

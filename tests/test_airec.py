"""The simulated AIREC (paper section V): model, conditions (Table II), taxels, outcomes, expert."""

# isort: off
import lerobot_hdpl  # noqa: F401  (first: picks the headless GL backend before mujoco loads; registers all)

# isort: on
import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from lerobot_hdpl.envs import ENVS, conditions
from lerobot_hdpl.envs.airec import (
    ACTION_NAMES,
    CONDITIONS,
    HOME_Q,
    STATE_NAMES,
    AirecBoxLiftEnv,
    AirecExpert,
    squeeze_axis,
)
from lerobot_hdpl.envs.task import LIFT_MIN_M

AIREC_ID = "lerobot_hdpl/AirecBoxLift-v0"
TASKS = ("fabric", "cardboard", "blue", "white", "untrained")
PAPER_WIDTHS = {"fabric": 0.332, "cardboard": 0.362, "blue": 0.348, "white": 0.348, "untrained": 0.406}
LEFT_TAXELS = slice(6, 14)
RIGHT_TAXELS = slice(20, 28)


@pytest.fixture(scope="module")
def env():
    e = AirecBoxLiftEnv(task="cardboard")
    yield e
    e.close()


def _box_yaw_deg(e) -> float:
    quat = e.data.qpos[e._box_qpos + 3 : e._box_qpos + 7]
    return float(2 * np.degrees(np.arctan2(quat[3], quat[0])))


def _run_expert_until(e, predicate, max_steps=151):
    """Steps the expert until predicate(obs, info) holds; returns (obs, info, step)."""
    obs = info = None
    for t in range(max_steps):
        obs, _, term, trunc, info = e.step(e.expert_action())
        if predicate(obs, info) or term or trunc:
            return obs, info, t
    return obs, info, max_steps


# ------------------------------------------------------------------------------ registration
def test_gym_id_names_and_env_type():
    assert AIREC_ID in gym.registry
    assert gym.registry[AIREC_ID].max_episode_steps == 151
    assert ENVS["airec"] is AirecBoxLiftEnv
    e = gym.make(AIREC_ID, task="untrained")
    obs, info = e.reset(seed=0)
    assert info["condition"]["object"] == "fabric_box_40.6cm_rotated" and info["condition"]["taught"] is False
    assert obs["agent_pos"].shape == (28,) and e.action_space.shape == (12,)
    u = e.unwrapped
    assert u.state_names[:6] == [f"left_joint_{i}" for i in range(1, 7)]
    assert u.state_names[6:14] == [f"left_{f}_force_{i}" for f in ("index", "middle") for i in range(1, 5)]
    assert u.state_names[14:] == [n.replace("left_", "right_") for n in u.state_names[:14]]
    assert u.action_names == [f"{s}_joint_{i}" for s in ("left", "right") for i in range(1, 7)]
    e.close()
    # the same names as the robots / datasets side uses
    from lerobot_hdpl.robots.names import AIREC_ACTION_NAMES, AIREC_STATE_NAMES

    assert list(STATE_NAMES) == AIREC_STATE_NAMES and list(ACTION_NAMES) == AIREC_ACTION_NAMES
    from lerobot.envs.configs import EnvConfig

    cfg = EnvConfig.get_choice_class("airec")(task="white")
    assert cfg.gym_id == AIREC_ID and cfg.gym_kwargs["task"] == "white" and cfg.episode_length == 151


def test_gymnasium_env_checker():
    e = gym.make(AIREC_ID, task="taught", disable_env_checker=True)
    check_env(e.unwrapped, skip_render_check=False)
    e.close()


# ------------------------------------------------------------------------------ the model
def test_model_is_two_seven_dof_arms_with_taxels(env):
    m = env.model
    for side in ("left", "right"):
        hinges = [m.joint(f"{side}_joint_{i}") for i in range(1, 8)]
        assert all(j.type[0] == mujoco.mjtJoint.mjJNT_HINGE for j in hinges)
        assert all(m.actuator(f"{side}_joint_{i}").trntype[0] == mujoco.mjtTrn.mjTRN_JOINT for i in range(1, 8))
        for finger in ("index", "middle"):
            for i in range(1, 5):
                assert m.sensor(f"{side}_{finger}_force_{i}").type[0] == mujoco.mjtSensor.mjSENS_TOUCH
    assert m.nmocap == 0, "hands are on actuated joints, not mocap"
    # Human-like link lengths: shoulder -> elbow 0.30 m, elbow -> wrist 0.25 m.
    assert m.body("left_forearm_link").pos[2] == pytest.approx(-0.30)
    assert m.body("left_wrist_link").pos[2] == pytest.approx(-0.25)
    # Only hands, box, table and floor collide.
    colliding = {m.geom(i).name for i in range(m.ngeom) if m.geom_contype[i] or m.geom_conaffinity[i]}
    hands = {f"{s}_{g}" for s in ("left", "right") for g in ("palm", "index_pad", "middle_pad")}
    assert colliding == hands | {"box_geom", "table_top", "floor"}
    # Lean rendering: no shadow maps, buffer sized to the 128 x 64 head frame.
    assert m.vis.quality.shadowsize == 0 and (m.vis.global_.offwidth, m.vis.global_.offheight) == (128, 64)
    assert not m.light_castshadow.any()


def test_home_pose_is_mirrored_and_held_joint_is_zero(env):
    obs, _ = env.reset(seed=0)
    s = obs["agent_pos"]
    np.testing.assert_allclose(s[:6], HOME_Q, atol=1e-6)
    np.testing.assert_array_equal(s[:6], s[14:20])  # mirrored axes: equal values, mirror poses
    left, right = (env.data.site(f"{side}_palm_site").xpos for side in ("left", "right"))
    np.testing.assert_allclose(left, right * np.array([1, -1, 1]), atol=1e-9)
    assert left[1] > 0.3  # left hand on the robot's left, clear of every box
    assert np.all(s[LEFT_TAXELS] == 0) and np.all(s[RIGHT_TAXELS] == 0)
    for _ in range(3):
        obs, *_ = env.step(env.robot.home_command())
    q7 = [env.data.joint(f"{side}_joint_7").qpos[0] for side in ("left", "right")]
    np.testing.assert_allclose(q7, 0.0, atol=1e-3)
    assert np.abs(obs["agent_pos"][:6] - HOME_Q).max() < 1e-3, "servos hold the home pose"


# ------------------------------------------------------------------------------ conditions
def test_task_names_and_condition_sets():
    assert set(CONDITIONS) == {"fabric", "cardboard", "blue", "white", "untrained", "taught"}
    taught = conditions("airec", "taught")
    assert len(taught) == 12  # 4 objects x 3 positions (48 demos = 12 conditions x 4 repetitions)
    assert sorted({c.width_m for c in taught}) == [0.332, 0.348, 0.362]
    assert len({c.object for c in taught}) == 4 and all(c.taught for c in taught)
    for task in TASKS:
        cs = conditions("airec", task)
        assert len(cs) == 3 and [c.position_index for c in cs] == [0, 1, 2]
        assert len({c.position for c in cs}) == 3
        ys = sorted(c.position[1] for c in cs)
        assert ys[0] < 0 < ys[-1], "positions left and right of centre: each arm takes its own path"
    (u,) = {c for c in conditions("airec", "untrained") if c.position_index == 0}
    assert u.width_m == 0.406 and u.yaw_deg == 90.0 and not u.taught
    # The objects differ in look, mass, friction and compliance.
    objects = [conditions("airec", t)[0] for t in TASKS]
    assert len({c.rgba for c in objects}) == 5
    assert len({c.mass_kg for c in objects}) >= 4
    fabric, cardboard, blue = (conditions("airec", t)[0] for t in ("fabric", "cardboard", "blue"))
    assert fabric.solref[0] > cardboard.solref[0] > blue.solref[0], "fabric softest, plastic stiffest"
    assert fabric.friction > cardboard.friction > blue.friction, "plastic most slippery"
    with pytest.raises(ValueError, match="unknown airec task"):
        conditions("airec", "glass")


@pytest.mark.parametrize("task", TASKS)
def test_condition_geometry(task):
    """Each condition's box has its size, mass, friction, compliance, colour, pose; it rests on the
    table, is too wide for one hand, and the hands at home do not touch it."""
    e = AirecBoxLiftEnv(task=task, position_jitter_m=0.0)
    for i, c in enumerate(conditions("airec", task)):
        obs, info = e.reset(seed=i)
        assert info["condition"]["position_index"] == i and info["condition"]["width_m"] == PAPER_WIDTHS[task]
        m = e.model
        g, b = m.geom("box_geom").id, m.body("box").id
        np.testing.assert_allclose(m.geom_size[g], [c.depth_m / 2, c.width_m / 2, c.height_m / 2])
        assert m.body_mass[b] == pytest.approx(c.mass_kg)
        assert m.geom_friction[g][0] == pytest.approx(c.friction)
        np.testing.assert_allclose(m.geom_solref[g], c.solref)
        np.testing.assert_allclose(m.geom_rgba[g], c.rgba)
        assert _box_yaw_deg(e) == pytest.approx(c.yaw_deg)
        start = e.box_pos
        np.testing.assert_allclose(start[:2], c.position, atol=1e-9)
        assert start[2] == pytest.approx(e.table_top_z + c.height_m / 2, abs=1e-3)
        # Extent across the squeeze (world y): the paper's width, or the depth when turned 90 deg.
        extent_y = 2 * np.abs(e.data.xmat[b].reshape(3, 3)[1]) @ m.geom_size[g]
        expected = c.depth_m if task == "untrained" else c.width_m
        assert extent_y == pytest.approx(expected, abs=1e-9)
        assert squeeze_axis(c)[1] == pytest.approx(expected / 2)
        assert extent_y > 0.3, "too wide for one hand (palm + fingers span < 0.2 m)"
        for _ in range(3):
            obs, *_ = e.step(e.robot.home_command())
        assert np.linalg.norm(e.box_pos - start) < 2e-3, "box rests where it was put"
        assert np.all(e.box_hold_forces() == 0) and np.all(obs["agent_pos"][LEFT_TAXELS] == 0)
    e.close()


# ------------------------------------------------------------------------------ sensors
def test_fingertip_taxels_rise_on_contact(env):
    obs, _ = env.reset(seed=4)
    assert np.all(obs["agent_pos"][LEFT_TAXELS] == 0) and np.all(obs["agent_pos"][RIGHT_TAXELS] == 0)
    obs, info, t = _run_expert_until(env, lambda o, i: i["both_grasped"])
    assert info["both_grasped"], "expert reaches a two-hand grasp"
    for _ in range(8):  # finish the squeeze
        obs, *_ = env.step(env.expert_action())
    s = obs["agent_pos"]
    for side in (LEFT_TAXELS, RIGHT_TAXELS):
        index, middle = s[side][:4], s[side][4:]
        assert index.sum() > 2.0 and middle.sum() > 2.0, "both fingertips feel the squeeze"
        assert np.all(s[side] >= 0)
    # the taxels measure (most of) the hands' normal force on the box: the pads take the squeeze
    hold = env.box_hold_forces()
    np.testing.assert_allclose([s[LEFT_TAXELS].sum(), s[RIGHT_TAXELS].sum()], hold, rtol=0.35)


def test_deeper_squeeze_gives_larger_fingertip_force(monkeypatch):
    totals = []
    for depth in (0.010, 0.030):
        monkeypatch.setattr(AirecExpert, "SQUEEZE_DEPTH_M", (depth, depth))
        e = AirecBoxLiftEnv(task="blue", position_jitter_m=0.0)
        e.reset(seed=1)
        _run_expert_until(e, lambda o, i: i["both_grasped"])
        for _ in range(10):
            obs, *_ = e.step(e.expert_action())
        totals.append(obs["agent_pos"][LEFT_TAXELS].sum() + obs["agent_pos"][RIGHT_TAXELS].sum())
        e.close()
    assert totals[1] > 1.5 * totals[0] > 0


def test_the_objects_friction_and_compliance_govern_the_grasp():
    """Hand-box contacts take the box's friction and solref (the hand geoms defer to the object),
    so a slippery box slips out of the same squeeze that holds the taught ones."""
    e = AirecBoxLiftEnv(task="fabric")
    e.reset(seed=0)
    _run_expert_until(e, lambda o, i: i["both_grasped"])
    m, d, c = e.model, e.data, e.condition
    hands = set(e._side_geoms[0]) | set(e._side_geoms[1])
    box = m.geom("box_geom").id
    contacts = [d.contact[i] for i in range(d.ncon) if {d.contact.geom[i][0], d.contact.geom[i][1]} & hands]
    assert contacts and all(box in (k.geom[0], k.geom[1]) for k in contacts)
    for k in contacts:
        assert k.friction[0] == pytest.approx(c.friction)
        assert k.solref[0] == pytest.approx(c.solref[0], rel=0.01)
    e.close()
    slippery = AirecBoxLiftEnv(task="blue", box_friction=0.05)
    slippery.reset(seed=0)
    for _ in range(151):
        _, _, term, trunc, info = slippery.step(slippery.expert_action())
        if term or trunc:
            break
    assert info["both_grasped"] and info["outcome"] != "success", info["end_reason"]
    slippery.close()


# ------------------------------------------------------------------------------ outcomes
def _open_hands_command(e, outward_m=0.10):
    """Joint targets moving both palms `outward_m` away from the box at their current height."""
    robot = e.robot
    q = [e.data.qpos[robot._qpos_adr[:6]].copy(), e.data.qpos[robot._qpos_adr[6:]].copy()]
    pos = robot.ik.forward(q)
    rot = [robot.ik.data.site_xmat[c.site_id].reshape(3, 3).copy() for c in robot.ik.chains]
    targets = [pos[0] + [0, outward_m, 0], pos[1] - [0, outward_m, 0]]
    return np.concatenate(robot.ik.solve(q, targets, rot, iterations=30)).astype(np.float32)


def test_opening_the_hands_in_the_air_is_a_fall():
    e = AirecBoxLiftEnv(task="cardboard")
    e.reset(seed=2)
    obs, info, _ = _run_expert_until(e, lambda o, i: e.box_pos[2] - e.box_start_pos[2] > 0.06)
    assert info["both_grasped"] and info["lifted"] and info["outcome"] == "running"
    release = _open_hands_command(e)
    for _ in range(30):
        obs, _, term, trunc, info = e.step(release)
        if term or trunc:
            break
    assert term and info["outcome"] == "fall" and info["is_success"] is False, info["end_reason"]
    e.close()


@pytest.mark.parametrize("seed", [0, 1])
def test_a_grip_that_loosens_just_above_the_lift_threshold_is_a_fall_not_put_back(seed):
    """The policies' slip: the hands open over a few steps as they go on rising, 3-4 cm up. The box
    is back on the table before a 10 Hz check samples its fall speed; before DROP_STEP_M this
    counted as lifted and put back, a success."""
    e = AirecBoxLiftEnv(task="cardboard")
    e.reset(seed=seed)
    obs, info, _ = _run_expert_until(e, lambda o, i: e.box_pos[2] - e.box_start_pos[2] > LIFT_MIN_M)
    assert info["lifted"] and info["outcome"] == "running" and e.box_pos[2] - e.box_start_pos[2] < 0.045
    release, opened = _open_hands_command(e), 0.0
    while True:
        opened = min(1.0, opened + 0.3)
        command = (1.0 - opened) * e.expert_action() + opened * release  # loosen while the lift goes on
        obs, _, term, trunc, info = e.step(command.astype(np.float32))
        if term or trunc:
            break
    assert term and info["outcome"] == "fall", (info["outcome"], info["end_reason"])
    e.close()


def test_jittery_joint_commands_lose_the_grasp():
    from lerobot_hdpl.envs.rollout import run_expert_episode

    e = AirecBoxLiftEnv(task="blue")
    jittery = [run_expert_episode(e, seed, jitter_std=0.08) for seed in range(3)]
    # 0.08 rad of independent noise per 10 Hz command shakes the box out of a squeeze grasp.
    assert [ep.outcome for ep in jittery].count("success") == 0
    assert sum(ep.outcome == "fall" for ep in jittery) >= 2
    again = run_expert_episode(e, 0, jitter_std=0.08)  # the noise is drawn from the seed
    np.testing.assert_array_equal(np.array(again.actions), np.array(jittery[0].actions))
    e.close()


def test_command_noise_moves_the_demonstrators_arms_but_not_its_commands():
    from lerobot_hdpl.envs.rollout import run_expert_episode

    e = AirecBoxLiftEnv(task="blue")
    plain, noisy = run_expert_episode(e, 0), run_expert_episode(e, 0, command_noise=0.03)
    assert plain.outcome == noisy.outcome == "success"
    np.testing.assert_array_equal(np.array(noisy.actions), np.array(plain.actions))  # the clean plan
    joints = [i for i, n in enumerate(e.state_names) if "_joint_" in n]
    moved = np.abs(np.array(noisy.states)[:, joints] - np.array(plain.states)[:, joints])
    assert moved[:2].max() == 0.0 and moved.max() > 0.02  # zero at the start, then the arms wander
    e.close()


def test_the_demonstrators_grasp_survives_a_right_hand_that_lifts_a_second_late():
    """The learned policy's falls come with an out-of-step lift (docs/investigations.md, "Why the AIREC
    grasps fall"); the demonstrator's grasp shows that such a lift alone does not drop the box."""
    from lerobot_hdpl.envs.rollout import run_expert_episode
    from lerobot_hdpl.experiments.grasp_stats import lift_steps

    e = AirecBoxLiftEnv(task="blue")
    demonstration = run_expert_episode(e, 1)
    heights = np.stack(demonstration.heights)
    left_lift, right_lift = lift_steps(heights)
    assert demonstration.outcome == "success" and left_lift is not None
    assert left_lift == right_lift  # both hands rise together
    assert heights[:, 2].max() > 0.08  # with the box

    e.reset(seed=1)
    late_from, held = left_lift - 6, None  # about where the lift command starts
    late_heights = [e.heights]
    for step in range(151):
        command = e.expert_action()
        if late_from <= step < late_from + 10:  # the right arm stays put for 10 steps (1 s)
            held = command[6:].copy() if held is None else held
            command[6:] = held
        _, _, term, trunc, info = e.step(command)
        late_heights.append(e.heights)
        if term or trunc:
            break
    late_left, late_right = lift_steps(np.stack(late_heights))
    assert late_right - late_left >= 5, (late_left, late_right)  # the lift was out of step ...
    assert info["outcome"] == "success", info["end_reason"]  # ... and the box stayed in the hands
    e.close()


def test_missing_the_box_is_a_fail():
    """An expert aiming 15 cm above the box closes its hands on air: never grasped with both."""
    e = AirecBoxLiftEnv(task="white")
    e.reset(seed=0)
    e.expert = AirecExpert(e.robot, e.condition, e.box_start_pos + [0, 0, 0.15], np.random.default_rng(0))
    for _ in range(151):
        _, _, term, trunc, info = e.step(e.expert_action())
        if term or trunc:
            break
    assert trunc and info["outcome"] == "fail" and not info["both_grasped"]
    assert info["end_reason"] == "never grasped with both hands"
    e.close()


def test_one_hand_only_is_a_fail():
    e = AirecBoxLiftEnv(task="fabric")
    e.reset(seed=1)
    for _ in range(151):
        a = e.expert_action()
        a[6:] = HOME_Q  # right arm stays home
        _, _, term, trunc, info = e.step(a)
        if term or trunc:
            break
    assert info["outcome"] == "fail" and not info["both_grasped"]
    e.close()


@pytest.mark.parametrize("task", TASKS)
def test_expert_succeeds_once_per_task(task):
    e = AirecBoxLiftEnv(task=task)
    e.reset(seed=5)
    lift = 0.0
    for _ in range(151):
        _, _, term, trunc, info = e.step(e.expert_action())
        lift = max(lift, e.box_pos[2] - e.box_start_pos[2])
        if term or trunc:
            break
    assert info["outcome"] == "success", info["end_reason"]
    assert info["step"] == 151 and lift > 0.08
    q7 = [e.data.joint(f"{side}_joint_7").qpos[0] for side in ("left", "right")]
    assert np.abs(q7).max() < 0.05, "joint 7 stays held"
    e.close()


def test_the_guarded_close_reaches_one_pose_for_every_box_and_waits_at_the_touch():
    """With `guarded_close` the commands up to the close are the same whatever box stands where;
    off centre the nearer face's hand touches first and waits there, felt by its taxels, and the box
    moves under 1.5 cm before the lift (the timed demonstrator's hands touch within a step of each
    other); every object is then lifted and put back."""
    e = AirecBoxLiftEnv(task="taught")
    table_top_z = e.table_top_z
    plans = []
    for task, position in (("cardboard", 0), ("untrained", 2)):
        condition = CONDITIONS[task][position]
        start = np.array([*condition.position, table_top_z + condition.height_m / 2])
        plans.append(AirecExpert(e.robot, condition, start, np.random.default_rng(7), guarded_close=True,
                                 table_top_z=table_top_z))
    closes = min(trajectory.steps[4] for plan in plans for trajectory in plan.trajectories)
    assert closes > 20
    for step in range(int(closes)):
        np.testing.assert_array_equal(plans[0].action(step), plans[1].action(step))
    assert not np.array_equal(plans[0].action(int(closes) + 8), plans[1].action(int(closes) + 8))
    e.close()

    for task in TASKS:
        e = AirecBoxLiftEnv(task=task, guarded_close=True)
        e.reset(seed=0)  # right of centre
        touches, waiting, moved = [None, None], [], 0.0
        for step in range(151):
            _, _, term, trunc, info = e.step(e.expert_action())
            forces = e.robot.hand_forces(e.data)
            touches = [t if t is not None or f < 0.2 else step for t, f in zip(touches, forces)]
            if (touches[0] is None) != (touches[1] is None):
                waiting.append(forces.max())
            if step < e.expert.phase_steps["lift"]:
                moved = max(moved, float(np.linalg.norm(e.box_pos[:2] - e.box_start_pos[:2])))
            if term or trunc:
                break
        assert info["outcome"] == "success", (task, info["end_reason"])
        assert touches[0] - touches[1] >= 5, (task, touches)  # the right hand, nearer its face, first
        assert np.median(waiting) > 0.3, task  # felt while it waits
        assert moved < 0.015, (task, moved)
        e.close()

    timed = AirecBoxLiftEnv(task="cardboard")
    timed.reset(seed=0)
    touches = [None, None]
    for step in range(80):
        timed.step(timed.expert_action())
        touches = [t if t is not None or f < 0.2 else step for t, f in zip(touches, timed.robot.hand_forces(timed.data))]
    assert None not in touches and abs(touches[0] - touches[1]) <= 2, touches
    timed.close()
    with pytest.raises(ValueError, match="TOMM's only"):
        AirecBoxLiftEnv(task="cardboard", guarded_close=True, squeeze_by_force=True)


# ------------------------------------------------------------------------------ seeds, clamping
def test_seed_reproduces_episode_bit_for_bit():
    runs = []
    for _ in range(2):
        e = AirecBoxLiftEnv(task="taught")
        obs, _ = e.reset(seed=17)
        trace = [obs["agent_pos"].copy()]
        for _ in range(50):
            a = e.expert_action()
            obs, *_ = e.step(a)
            trace += [a, obs["agent_pos"].copy(), obs["pixels"]["left"].copy(), obs["pixels"]["right"].copy()]
        runs.append(trace)
        e.close()
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)


def test_seeds_vary_the_expert_like_a_person(env):
    draws = []
    for seed in (0, 3, 6):  # same condition (3 positions), three repetitions
        env.reset(seed=seed)
        assert env.condition_info["position_index"] == 0
        ex = env.expert
        draws.append((ex.squeeze_depth_m, ex.lift_height_m, ex.action(25).copy(), ex.action(70).copy()))
    assert len({round(d[0], 6) for d in draws}) == 3 and len({round(d[1], 6) for d in draws}) == 3
    assert not np.allclose(draws[0][2], draws[1][2], atol=1e-3)
    assert not np.allclose(draws[1][3], draws[2][3], atol=1e-3)


def test_out_of_range_joint_targets_are_clamped(env):
    env.reset(seed=0)
    far = np.full(12, 9.0, dtype=np.float32)
    far[::2] = -9.0
    _, _, _, _, info = env.step(far)
    assert info["action_clamped"] is True
    np.testing.assert_allclose(env._command, np.clip(far, env.robot.action_low, env.robot.action_high))
    for _ in range(20):
        obs, *_ = env.step(far)
    q = obs["agent_pos"][np.r_[0:6, 14:20]]
    assert np.all(q >= env.robot.action_low - 0.02) and np.all(q <= env.robot.action_high + 0.02)
    assert np.all(np.isfinite(obs["agent_pos"]))
    _, _, _, _, info = env.step(env.expert_action())
    assert info["action_clamped"] is False
    with pytest.raises(ValueError, match=r"NaN or inf in \['left_joint_3'\]"):
        bad = np.zeros(12, dtype=np.float32)
        bad[2] = np.nan
        env.step(bad)
    with pytest.raises(ValueError, match=r"shape \(12,\)"):
        env.step(np.zeros(6, dtype=np.float32))


def test_random_and_adversarial_actions_never_crash():
    e = AirecBoxLiftEnv(task="taught")
    low, high = e.robot.action_low, e.robot.action_high
    rng = np.random.default_rng(0)
    sequences = {
        "random": lambda t: rng.uniform(low - 0.5, high + 0.5),
        "corners": lambda t: (low, high)[t % 2],  # full-range jumps every step, hands through the box
    }
    for seed, (name, policy) in enumerate(sequences.items()):
        obs, info = e.reset(seed=seed)
        for t in range(151):
            obs, _, term, trunc, info = e.step(np.asarray(policy(t), dtype=np.float32))
            s = obs["agent_pos"]
            assert np.all(np.isfinite(s)) and np.all(np.abs(s[np.r_[0:6, 14:20]]) < 4.0), name
            assert np.all(np.abs(s) < 1e5), f"{name}: taxels blew up"
            if term or trunc:
                break
        assert info["outcome"] in ("fall", "fail") and info["unstable"] is False, (name, info["end_reason"])
    e.close()


# ------------------------------------------------------------------------------ slow: success rate
@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_expert_success_rate_at_least_95_percent(task):
    """>= 95% success over 24 seeds (8 per table position) for every condition."""
    e = AirecBoxLiftEnv(task=task)
    outcomes = []
    for seed in range(24):
        e.reset(seed=seed)
        for _ in range(151):
            _, _, term, trunc, info = e.step(e.expert_action())
            if term or trunc:
                break
        outcomes.append(info["outcome"])
    e.close()
    assert outcomes.count("success") / len(outcomes) >= 0.95, outcomes


# ------------------------------------------------------------------------------ through LeRobot
def test_lerobot_env_type_and_eval_rollout_read_success():
    """`--env.type=airec --env.task=untrained`: features, make_env, and lerobot-eval's rollout
    (the expert standing in for a policy) reading is_success at the end."""
    import torch
    from lerobot.envs.factory import make_env, make_env_config
    from lerobot.envs.utils import env_to_policy_features
    from lerobot.processor import PolicyProcessorPipeline
    from lerobot.processor.converters import policy_action_to_transition, transition_to_policy_action
    from lerobot.scripts.lerobot_eval import rollout

    cfg = make_env_config("airec", task="untrained")
    feats = env_to_policy_features(cfg)
    assert feats["observation.state"].shape == (28,) and feats["action"].shape == (12,)
    assert feats["observation.images.left"].shape == (3, 64, 64)
    vec = make_env(cfg, n_envs=1)["airec"][0]

    class ExpertPolicy(torch.nn.Module):
        def reset(self):
            pass

        def select_action(self, batch):
            assert batch["observation.state"].shape[1:] == (28,)
            return torch.from_numpy(np.stack(vec.call("expert_action")))

    env_pre, env_post = cfg.get_env_processors()
    pre = PolicyProcessorPipeline(steps=[])
    post = PolicyProcessorPipeline(
        steps=[], to_transition=policy_action_to_transition, to_output=transition_to_policy_action
    )
    out = rollout(vec, ExpertPolicy(), env_pre, env_post, pre, post, seeds=[4])
    assert out["action"].shape == (1, 151, 12)
    assert out["done"][:, -1].all() and out["success"][:, -1].all()
    vec.close()


def test_face_gaps_follow_the_squeeze_axis_of_the_turned_untaught_box():
    """The untaught box stands turned 90 degrees: its faces the hands squeeze are across its depth,
    along world y, so the figures' face gaps must close to about zero there, as on a taught box."""
    closest = {}
    for task in ("untrained", "cardboard"):
        e = AirecBoxLiftEnv(task=task)
        e.reset(seed=1)
        gaps = [e.face_gaps_m]
        for _ in range(60):
            e.step(e.expert_action())
            gaps.append(e.face_gaps_m)
        closest[task] = np.min(gaps, axis=0)
        assert gaps[0].min() > 0.05, (task, gaps[0])  # the hands start well outside their faces
        e.close()
    for task, gap in closest.items():
        assert np.all(np.abs(gap) < 0.02), (task, gap)

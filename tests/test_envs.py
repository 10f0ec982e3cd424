"""The generic box-lifting env through TOMM: registration, Gymnasium checker, seeding, bad input."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import lerobot_hdpl  # noqa: F401  (registers everything)
from lerobot_hdpl.envs import ENVS, conditions
from lerobot_hdpl.envs.tomm import TOMM_ACTION_HIGH, TOMM_ACTION_LOW, TommBoxLiftEnv

TOMM_ID = "lerobot_hdpl/TommBoxLift-v0"


@pytest.fixture(scope="module")
def env():
    e = TommBoxLiftEnv(task="box_26cm")
    yield e
    e.close()


def test_gym_ids_and_registry():
    assert TOMM_ID in gym.registry
    assert gym.registry[TOMM_ID].max_episode_steps == 180
    assert "tomm" in ENVS
    e = gym.make(TOMM_ID, task="box_22cm")
    obs, info = e.reset(seed=0)
    assert info["condition"]["object"] == "cardboard_22cm"
    assert info["condition"]["taught"] is False
    assert e.unwrapped.state_names[:5] == ["left_hand_x", "left_hand_y", "left_hand_z", "left_force", "left_proximity"]
    assert e.unwrapped.action_names == [f"{s}_hand_{a}" for s in ("left", "right") for a in "xyz"]
    e.close()


def test_gymnasium_env_checker():
    e = gym.make(TOMM_ID, task="taught", disable_env_checker=True)
    check_env(e.unwrapped, skip_render_check=False)
    e.close()


def test_observation_layout(env):
    obs, info = env.reset(seed=3)
    assert set(obs) == {"pixels", "agent_pos"}
    for side in ("left", "right"):
        img = obs["pixels"][side]
        assert img.shape == (64, 64, 3) and img.dtype == np.uint8
        assert img.std() > 5, "image should show a scene, not a flat colour"
    assert not np.array_equal(obs["pixels"]["left"], obs["pixels"]["right"])
    assert obs["agent_pos"].shape == (10,) and obs["agent_pos"].dtype == np.float32
    assert info["outcome"] == "running" and info["is_success"] is False
    # Left hand on the robot's left (+y), right hand on its right.
    assert obs["agent_pos"][1] > 0.1 and obs["agent_pos"][6] < -0.1


def test_seed_reproduces_episode_bit_for_bit():
    rng = np.random.default_rng(7)
    actions = [rng.uniform(TOMM_ACTION_LOW, TOMM_ACTION_HIGH).astype(np.float32) for _ in range(6)]
    runs = []
    for _ in range(2):
        e = TommBoxLiftEnv(task="taught")
        obs, _ = e.reset(seed=11)
        trace = [obs["agent_pos"].copy(), obs["pixels"]["left"].copy(), e.expert_action()]
        for a in actions:
            obs, *_ = e.step(a)
            trace += [obs["agent_pos"].copy(), obs["pixels"]["right"].copy()]
        runs.append(trace)
        e.close()
    for a, b in zip(*runs, strict=True):
        assert np.array_equal(a, b)


def test_different_seeds_vary_the_expert(env):
    env.reset(seed=0)
    first = [env.unwrapped.expert.action(t) for t in (20, 60, 80)]
    env.reset(seed=3)  # same condition (3 positions), another repetition
    second = [env.unwrapped.expert.action(t) for t in (20, 60, 80)]
    assert env.condition_info["position_index"] == 0 and env.condition_info["repetition"] == 1
    assert not all(np.allclose(a, b, atol=1e-3) for a, b in zip(first, second, strict=True))


def test_options_pick_condition_and_repetition():
    e = TommBoxLiftEnv(task="taught")
    _, info = e.reset(seed=123, options={"condition_index": 3, "repetition": 2, "lerobot_new_rollout": True})
    assert info["condition"]["object"] == "cardboard_32cm"
    assert info["condition"]["position_index"] == 1
    assert info["condition"]["repetition"] == 2
    with pytest.raises(ValueError, match="condition_index"):
        e.reset(seed=0, options={"condition_index": 6})
    e.close()


def test_taught_cycles_sizes_and_positions():
    cs = conditions("tomm", "taught")
    assert len(cs) == 6
    assert sorted({c.width_m for c in cs}) == [0.26, 0.32]
    assert {c.position_index for c in cs} == {0, 1, 2}
    assert all(c.taught for c in cs)
    assert [c.width_m for c in conditions("tomm", "box_22cm")] == [0.22] * 3
    with pytest.raises(ValueError, match="unknown tomm task"):
        conditions("tomm", "box_99cm")
    with pytest.raises(ValueError, match="unknown robot"):
        conditions("robby", "taught")


@pytest.mark.parametrize("task", ["box_26cm", "box_32cm", "box_22cm"])
def test_condition_geometry(task):
    """Each condition's box: the size, mass and position it names, resting on the table."""
    e = TommBoxLiftEnv(task=task, position_jitter_m=0.0)
    widths = []
    for i, c in enumerate(conditions("tomm", task)):
        e.reset(seed=i)
        m = e.model
        g = m.geom("box_geom").id
        np.testing.assert_allclose(m.geom_size[g], [c.depth_m / 2, c.width_m / 2, c.height_m / 2])
        assert m.body_mass[m.body("box").id] == pytest.approx(c.mass_kg)
        pos = e.box_pos
        np.testing.assert_allclose(pos[:2], c.position, atol=1e-9)
        assert pos[2] == pytest.approx(e.table_top_z + c.height_m / 2, abs=1e-3)
        widths.append(c.width_m)
        # Wider than one hand can span: the palm pad is 9 cm long, 9 cm tall.
        assert c.width_m > 0.2
        # Let physics run: the box stays put on the table.
        hold = e._command.astype(np.float32)  # keep the hands at home
        for _ in range(3):
            e.step(hold)
        assert np.linalg.norm(e.box_pos - pos) < 2e-3
    assert widths == [float(task[4:6]) / 100] * 3
    e.close()


def test_positions_differ_and_are_off_centre():
    ys = sorted(c.position[1] for c in conditions("tomm", "box_26cm"))
    assert len(set(ys)) == 3 and ys[0] < 0 < ys[-1]


def test_box_overrides():
    e = TommBoxLiftEnv(task="box_26cm", box_width=0.30, box_mass=0.5, box_friction=0.7, box_position=(0.6, 0.02),
                       box_yaw_deg=10.0, box_rgba=(0.1, 0.2, 0.9, 1.0), position_jitter_m=0.0)
    e.reset(seed=0)
    m = e.model
    g = m.geom("box_geom").id
    assert m.geom_size[g][1] == pytest.approx(0.15)
    assert m.body_mass[m.body("box").id] == pytest.approx(0.5)
    assert m.geom_friction[g][0] == pytest.approx(0.7)
    np.testing.assert_allclose(m.geom_rgba[g], (0.1, 0.2, 0.9, 1.0))
    np.testing.assert_allclose(e.box_pos[:2], (0.6, 0.02))
    quat = e.data.qpos[e._box_qpos + 3 : e._box_qpos + 7]
    assert 2 * np.degrees(np.arctan2(quat[3], quat[0])) == pytest.approx(10.0)
    e.close()
    with pytest.raises(TypeError, match="unknown box override"):
        TommBoxLiftEnv(box_colour=(1, 0, 0, 1))
    with pytest.raises(ValueError, match="positive"):
        TommBoxLiftEnv(box_width=-0.1)


@pytest.mark.parametrize(
    "bad, match",
    [
        (np.zeros(5), r"shape \(6,\)"),
        (np.zeros((2, 6)), r"shape \(6,\)"),
        (np.zeros(12), r"shape \(6,\)"),
        (np.array([0.5, 0.2, np.nan, 0.5, -0.2, 0.9]), r"NaN or inf in \['left_hand_z'\]"),
        (np.array([0.5, 0.2, 0.9, np.inf, -0.2, -np.inf]), r"NaN or inf in \['right_hand_x', 'right_hand_z'\]"),
    ],
)
def test_bad_actions_raise_clear_errors(env, bad, match):
    env.reset(seed=0)
    with pytest.raises(ValueError, match=match):
        env.step(bad)


def test_batch_of_one_is_accepted(env):
    env.reset(seed=0)
    env.step(env.expert_action()[None, :])


def test_out_of_workspace_targets_are_clamped(env):
    env.reset(seed=0)
    far = np.array([5.0, 5.0, -3.0, -5.0, -5.0, 9.0], dtype=np.float32)
    _, _, _, _, info = env.step(far)
    assert info["action_clamped"] is True
    np.testing.assert_allclose(env._command, np.clip(far, TOMM_ACTION_LOW, TOMM_ACTION_HIGH))
    for _ in range(25):
        obs, *_ = env.step(far)
    # Hands stay within (reach of) the workspace box; neither sinks into the table.
    assert obs["agent_pos"][2] > env.table_top_z and obs["agent_pos"][7] > env.table_top_z
    assert np.all(np.isfinite(obs["agent_pos"]))
    _, _, _, _, info = env.step(env.expert_action())
    assert info["action_clamped"] is False


def _assert_sane(obs, info):
    assert np.all(np.isfinite(obs["agent_pos"]))
    s = obs["agent_pos"]
    positions = np.r_[s[0:3], s[5:8]]
    assert np.all(np.abs(positions) < 3.0), "hands flew away"
    assert np.all(np.abs(s) < 1e5), "forces blew up"
    assert info["outcome"] in ("running", "success", "force_error", "fail")


def test_random_actions_never_crash():
    e = TommBoxLiftEnv(task="taught")
    rng = np.random.default_rng(0)
    for ep in range(2):
        obs, info = e.reset(seed=ep)
        for _ in range(180):
            obs, _, term, trunc, info = e.step(rng.uniform(TOMM_ACTION_LOW - 0.3, TOMM_ACTION_HIGH + 0.3))
            _assert_sane(obs, info)
            if term or trunc:
                break
        assert term or trunc
        assert info["unstable"] is False
    e.close()


def test_adversarial_actions_never_crash():
    """Corner-to-corner jumps every step, hands driven through each other, into the table and the box."""
    e = TommBoxLiftEnv(task="box_32cm")
    corners = [TOMM_ACTION_LOW, TOMM_ACTION_HIGH, np.r_[TOMM_ACTION_HIGH[:3], TOMM_ACTION_LOW[3:]]]
    crossed = np.array([0.55, -0.10, 0.80, 0.55, 0.10, 0.80])  # each hand past the middle, low
    for sequence in (corners, [crossed, TOMM_ACTION_HIGH]):
        obs, info = e.reset(seed=1)
        for t in range(180):
            obs, _, term, trunc, info = e.step(np.asarray(sequence[t % len(sequence)], dtype=np.float32))
            _assert_sane(obs, info)
            if term or trunc:
                break
        assert info["outcome"] in ("force_error", "fail")
        # A finished episode stays finished and keeps returning finite observations.
        obs, _, term, _, info2 = e.step(np.asarray(crossed, dtype=np.float32))
        assert term and info2["outcome"] == info["outcome"]
        _assert_sane(obs, info2)
    e.close()


def test_step_before_reset_is_an_error():
    e = TommBoxLiftEnv()
    with pytest.raises(RuntimeError, match="reset"):
        e.step(np.zeros(6, dtype=np.float32))
    e.close()


def test_render_is_the_head_frame(env):
    obs, _ = env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (64, 128, 3)
    assert np.array_equal(frame[:, :64], obs["pixels"]["left"])
    assert np.array_equal(frame[:, 64:], obs["pixels"]["right"])


def test_physics_blow_up_ends_the_episode_with_a_clear_outcome(monkeypatch):
    """If MuJoCo ever diverges, the episode ends (fail, unstable) and observations stay finite."""
    import mujoco

    warnings = []
    previous = mujoco.get_mju_user_warning()
    mujoco.set_mju_user_warning(warnings.append)  # instead of MUJOCO_LOG.TXT in the working directory
    try:
        _run_blow_up(monkeypatch)
    finally:
        mujoco.set_mju_user_warning(previous)
    assert any("unstable" in w.lower() for w in warnings)


def _run_blow_up(monkeypatch):
    e = TommBoxLiftEnv(task="box_26cm")
    e.reset(seed=0)
    original = e.robot.apply_command
    calls = {"n": 0}

    def corrupting(data, command):
        original(data, command)
        calls["n"] += 1
        if calls["n"] > 7:
            data.qvel[:] = 1e12  # a diverging integrator, as far as the checks can tell
            data.ctrl[:] = np.nan

    monkeypatch.setattr(e.robot, "apply_command", corrupting)
    obs, _, term, trunc, info = e.step(e.expert_action())
    assert not term  # the first step (5 ticks) was fine
    obs, _, term, trunc, info = e.step(e.expert_action())
    assert term and not trunc
    assert info["outcome"] == "fail" and info["unstable"] is True
    assert "physics unstable" in info["end_reason"]
    assert np.all(np.isfinite(obs["agent_pos"]))
    assert np.all(np.isfinite(e.data.qpos)) and np.all(np.isfinite(e.data.qvel))
    e.close()


def test_seed_reproduces_after_other_episodes():
    """An env that has run other conditions (other box sizes) replays a seed exactly like a fresh one."""
    used = TommBoxLiftEnv(task="taught")
    used.reset(seed=1)  # the 32 cm box
    for _ in range(40):
        used.step(used.expert_action())
    fresh = TommBoxLiftEnv(task="taught")
    traces = []
    for e in (used, fresh):
        obs, _ = e.reset(seed=4)  # a 26 cm box
        trace = [obs["agent_pos"].copy()]
        for _ in range(60):
            obs, *_ = e.step(e.expert_action())
            trace += [obs["agent_pos"].copy(), obs["pixels"]["left"].copy()]
        traces.append(trace)
    for a, b in zip(*traces, strict=True):
        assert np.array_equal(a, b)
    used.close()
    fresh.close()


def test_command_noise_wanders_with_its_std_and_correlation_time():
    from lerobot_hdpl.envs.expert import CommandNoise

    noise = CommandNoise(0.03, size=2000, rng=np.random.default_rng(0), correlation_steps=10)
    command = np.ones(2000, dtype=np.float32)
    offsets = np.stack([noise(command) - command for _ in range(200)])  # (steps, dims)
    assert offsets.dtype == np.float32 and np.all(offsets[0] == 0.0)  # starts on the demonstrator's command
    late = offsets[100:]  # ten correlation times in: stationary
    assert late.std() == pytest.approx(0.03, rel=0.05)
    # Step-to-step correlation exp(-1/10) = 0.905: a slow wander, not jitter the servos would smooth away.
    lag1 = np.mean(late[1:] * late[:-1]) / np.mean(late * late)
    assert lag1 == pytest.approx(np.exp(-0.1), abs=0.02)
    with pytest.raises(ValueError, match="std must be a finite number >= 0, got nan"):
        CommandNoise(float("nan"), size=2, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="std must be a finite number >= 0, got nan"):
        CommandNoise.for_episode(float("nan"), size=2, seed=0)  # not taken for "no noise"
    assert CommandNoise.for_episode(0.0, size=2, seed=0) is None
    with pytest.raises(ValueError, match="correlation time must be > 0 steps, got 0"):
        CommandNoise(0.03, size=2, rng=np.random.default_rng(0), correlation_steps=0)


def test_expert_is_made_at_reset_and_refuses_what_cannot_act():
    e = TommBoxLiftEnv(task="box_26cm")
    with pytest.raises(RuntimeError, match="reset"):
        e.expert
    e.reset(seed=0)
    with pytest.raises(TypeError, match="action.*dict"):
        e.expert = {"action": None}
    assert e.expert.action(0).shape == (6,)
    e.close()


@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_ease_grip_relaxes_the_squeeze_on_the_set_down_box_only(robot):
    """With `ease_grip` the demonstrator's plan is the same up to the put-down (same draws), the box
    is lifted and set down as before, and the touch falls well below the holding squeeze before the
    hands let go; without it the hands let go from the full squeeze."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    episodes, touch = {}, {}
    for ease in (False, True):
        env = ENVS[robot](task="taught", ease_grip=ease, render_mode=None)
        ep = run_expert_episode(env, seed=2)
        base = env.unwrapped
        assert base.ease_grip is ease and ep.outcome == "success"
        force = [i for i, n in enumerate(base.robot.state_names) if "force" in n]
        states = np.asarray(ep.states)
        phases = base.expert.phase_steps
        # states[k] is the observation after k commands; the last one before the hands open
        touch[ease] = (states[int(phases["hold"]), force].sum(), states[int(phases["release"]), force].sum())
        episodes[ease] = (ep, int(phases["put_down"]))
        env.close()
    (plain, put_down), (eased, _) = episodes[False], episodes[True]
    np.testing.assert_array_equal(np.asarray(plain.actions)[:put_down], np.asarray(eased.actions)[:put_down])
    held_firm, letting_go_firm = touch[False]
    held_eased, letting_go_eased = touch[True]
    assert held_eased == pytest.approx(held_firm, rel=0.05)
    assert letting_go_firm > 0.6 * held_firm  # the plain demonstrator lets go from the full squeeze
    assert letting_go_eased < 0.35 * held_eased, (letting_go_eased, held_eased)


@pytest.mark.parametrize("guarded_close", [False, True])
@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_stay_after_release_leaves_the_opened_hands_by_the_box_instead_of_taking_them_home(robot, guarded_close):
    """With `stay_after_release` the demonstrator's plan is the same up to the release (same draws)
    and the box is put back as before; then its hands stay where they opened, still, to the end,
    where without it they go back to the home pose they started from."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    commands = {}
    for stay in (False, True):
        env = ENVS[robot](task="taught", stay_after_release=stay, guarded_close=guarded_close, render_mode=None)
        ep = run_expert_episode(env, seed=4)
        assert env.unwrapped.stay_after_release is stay and ep.outcome == "success", ep.outcome
        # the step the hands have opened by (a command is the pose of the next step)
        opened = int(env.unwrapped.expert.phase_steps["retract"])
        commands[stay] = (np.asarray(ep.actions), opened)
        env.close()
    (home_bound, opened), (staying, _) = commands[False], commands[True]
    np.testing.assert_array_equal(home_bound[:opened], staying[:opened])
    assert np.abs(home_bound[-1] - home_bound[0]).max() < 0.02  # back home
    assert np.abs(staying[-1] - staying[0]).max() > 0.1  # far from home (TOMM: m, AIREC: rad) ...
    assert np.abs(staying[-1] - staying[opened + 2]).max() < 0.01  # ... where the hands opened, still


@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_squeeze_depth_sets_how_hard_the_demonstrator_grips_and_nothing_else(robot):
    """`squeeze_depth_m` replaces the demonstrator's own depth range, draw for draw: the same plan
    otherwise (lift height), a deeper squeeze gives a harder grip on the box, and both still lift it."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    grip = {}
    for depth in (None, (0.006, 0.006), (0.030, 0.030)):
        env = ENVS[robot](task="taught", squeeze_depth_m=depth, render_mode=None)
        forces = []
        env.reset(seed=3)
        squeezed = int(env.expert.phase_steps["lift"])
        ep = run_expert_episode(env, seed=3, on_step=lambda e: forces.append(e.box_hold_forces().mean()))
        grip[depth] = (env.expert.squeeze_depth_m, env.expert.lift_height_m, forces[squeezed - 1], ep.outcome)
        env.close()
    default, shallow, deep = grip[None], grip[(0.006, 0.006)], grip[(0.030, 0.030)]
    assert (shallow[0], deep[0]) == (0.006, 0.030) and shallow[0] < default[0] < deep[0]
    assert default[1] == shallow[1] == deep[1]  # the other draws are the same
    assert shallow[2] < default[2] < deep[2], (shallow, default, deep)
    assert default[3] == deep[3] == "success", (default, deep)


def test_the_demonstrator_settings_change_its_plan_and_not_the_scene():
    """`figures` runs a policy's probe episodes in an env made with its demonstrator's settings: the
    same seed must give the same scene and the same physics under the same commands."""
    plain = ENVS["tomm"](task="box_22cm", render_mode=None)
    guarded = ENVS["tomm"](task="box_22cm", render_mode=None, ease_grip=True, guarded_close=True)
    try:
        observations = [env.reset(seed=7)[0] for env in (plain, guarded)]
        commands = np.linspace(plain.action_space.low, plain.action_space.high, 6)[1:-1].astype(np.float32)
        for command in commands:
            observations += [env.step(command)[0] for env in (plain, guarded)]
        for a, b in zip(observations[::2], observations[1::2], strict=True):
            np.testing.assert_array_equal(a["agent_pos"], b["agent_pos"])
            for side in a["pixels"]:
                np.testing.assert_array_equal(a["pixels"][side], b["pixels"][side])
        assert not np.allclose(plain.expert_action(), guarded.expert_action())  # but another plan
    finally:
        plain.close(), guarded.close()


@pytest.mark.parametrize(("depth", "match"), [((0.02,), "two numbers"), (("a", 0.01), "two numbers"),
                                              ((0.02, 0.01), "low <= high"), ((0.0, 0.2), "<= 0.06"),
                                              ((float("nan"), 0.01), "nan")])
def test_a_bad_squeeze_depth_is_refused_by_name(depth, match):
    with pytest.raises(ValueError, match=f"squeeze_depth_m.*{match}"):
        TommBoxLiftEnv(task="box_26cm", squeeze_depth_m=depth)


@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_an_eased_grip_clear_of_the_faces_leaves_no_touch_before_the_hands_open(robot):
    """`eased_grip_depth_m` 1 cm clear: the hands back off the set-down box before they open; the plan is the
    same up to the put-down, and the demonstrator still succeeds."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    runs = {}
    for depth in (None, -0.01):
        env = ENVS[robot](task="taught", ease_grip=True, eased_grip_depth_m=depth, render_mode=None)
        ep = run_expert_episode(env, seed=2)
        force = [i for i, n in enumerate(env.robot.state_names) if "force" in n]
        phases = env.expert.phase_steps
        runs[depth] = (ep, int(phases["put_down"]), np.asarray(ep.states)[int(phases["release"]), force].sum(),
                       np.asarray(ep.states)[int(phases["hold"]), force].sum())
        env.close()
    (eased, put_down, eased_touch, held), (clear, _, clear_touch, _) = runs[None], runs[-0.01]
    assert eased.outcome == clear.outcome == "success"
    np.testing.assert_array_equal(np.asarray(eased.actions)[:put_down], np.asarray(clear.actions)[:put_down])
    assert 0.05 * held < eased_touch < 0.35 * held, (eased_touch, held)  # 3 mm inside: a light touch
    assert clear_touch < 0.02 * held, (clear_touch, held)  # clear of the faces: none


@pytest.mark.parametrize(("kwargs", "match"), [({"eased_grip_depth_m": -0.005}, "needs ease_grip=True"),
                                               ({"ease_grip": True, "eased_grip_depth_m": 0.05}, "within -0.02..0.01"),
                                               ({"ease_grip": True, "eased_grip_depth_m": float("nan")}, "within"),
                                               ({"ease_grip": True, "eased_grip_depth_m": "deep"}, "a number of metres")])
def test_a_bad_eased_grip_depth_is_refused_by_name(kwargs, match):
    with pytest.raises(ValueError, match=f"eased_grip_depth_m.*{match}"):
        TommBoxLiftEnv(task="box_26cm", **kwargs)


def test_the_guarded_close_reaches_the_same_pose_for_every_box_and_stops_at_the_touch():
    """`guarded_close`: with the same seed, the demonstrator's commands up to its close are the same
    for a narrow box right of centre and a wide one left of it; each hand then closes at a steady
    speed and stops where its palm meets the face (proximity ~0, no squeeze yet), and it succeeds."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    runs = {}
    for task, position in (("box_22cm", 0), ("box_32cm", 2)):
        env = TommBoxLiftEnv(task=task, guarded_close=True, render_mode=None)
        ep = run_expert_episode(env, seed=4, options={"condition_index": position})
        assert ep.outcome == "success" and env.condition.position_index == position
        states = np.asarray(ep.states)
        for k, traj in enumerate(env.expert.trajectories):
            close, touch = int(np.ceil(traj.steps[4])), int(traj.steps[5])
            step = np.diff(np.asarray([traj(t) for t in range(close, touch)]), axis=0)
            np.testing.assert_allclose(step, np.broadcast_to(step[0], step.shape), atol=1e-9)  # a steady close
            prox, force = states[touch + 2, 5 * k + 4], states[touch + 2, 5 * k + 3]
            assert prox < 0.004 and force < 2.0, (task, k, prox, force)  # at the face, not pressing
            assert states[close, 5 * k + 4] > 0.03  # and well away from it when the close began
        runs[task] = (np.asarray(ep.actions), min(int(t.steps[4]) for t in env.expert.trajectories))
        env.close()
    (narrow, close_narrow), (wide, close_wide) = runs["box_22cm"], runs["box_32cm"]
    assert close_narrow == close_wide
    np.testing.assert_array_equal(narrow[:close_narrow], wide[:close_wide])
    assert np.abs(narrow[close_narrow + 10] - wide[close_wide + 10]).max() > 0.01  # the close finds each box


def test_a_hesitant_close_waits_stops_and_still_ends_at_the_touch():
    """`close_hesitation_steps`: each hand holds at its pre-grasp pose, closes at a steady speed,
    stops part-way, goes on at the same speed and ends at the touch (proximity ~0, not pressing);
    the episode succeeds, and over seeds the hands start their closes further out of step than
    without the pauses. Without it the plan is the one recorded before the option existed."""
    from lerobot_hdpl.envs.rollout import run_expert_episode

    hesitation = 10.0
    env = TommBoxLiftEnv(task="box_22cm", guarded_close=True, close_hesitation_steps=hesitation, render_mode=None)
    ep = run_expert_episode(env, seed=3, options={"condition_index": 0})
    assert ep.outcome == "success"
    states = np.asarray(ep.states)
    for k, traj in enumerate(env.expert.trajectories):
        t_close, t_go, t_stopped, t_going, t_touch = traj.steps[4:9]
        assert t_go - t_close <= hesitation and t_going - t_stopped <= hesitation
        pre, stopped, touch = traj.values[4], traj.values[6], traj.values[8]
        for t in range(int(np.ceil(t_close)), int(t_go) + 1):
            np.testing.assert_array_equal(traj(t), pre)  # waiting before the close
        for t in range(int(np.ceil(t_stopped)), int(t_going) + 1):
            np.testing.assert_array_equal(traj(t), stopped)  # stopped part-way
        before_stop = np.linalg.norm(stopped - pre) / (t_stopped - t_go)
        after_stop = np.linalg.norm(touch - stopped) / (t_touch - t_going)
        assert before_stop == pytest.approx(after_stop)  # the same steady close on both sides of the stop
        prox, force = states[int(t_touch) + 2, 5 * k + 4], states[int(t_touch) + 2, 5 * k + 3]
        assert prox < 0.004 and force < 2.0, (k, prox, force)  # at the face, not pressing

    def start_lags(env, go_keyframe):
        """Right hand's close start minus the left's, over 48 seeds."""
        lags = []
        for seed in range(48):
            env.reset(seed=seed)
            left, right = env.expert.trajectories
            lags.append(right.steps[go_keyframe] - left.steps[go_keyframe])
        return np.asarray(lags)

    steady = TommBoxLiftEnv(task="box_22cm", guarded_close=True, render_mode=None)
    assert start_lags(env, 5).std() > 1.2 * start_lags(steady, 4).std()
    unasked = TommBoxLiftEnv(task="box_22cm", guarded_close=True, close_hesitation_steps=0, render_mode=None)
    steady.reset(seed=5), unasked.reset(seed=5)
    for a, b in zip(steady.expert.trajectories, unasked.expert.trajectories, strict=True):
        np.testing.assert_array_equal(a.steps, b.steps)
        np.testing.assert_array_equal(a.values, b.values)
    for e in (env, steady, unasked):
        e.close()


def test_a_squeeze_by_force_follows_the_force_the_palm_senses():
    """`squeeze_by_force`: while the box is held, each palm's force stays near the force the plan's
    depth would give on the pad's spring, and each command along the palm normal is the hand's
    position less the force shortfall over the spring; a palm that reads 4 N too much is squeezed
    about 4 N less, so the press follows the sensed force, not a place."""
    from lerobot_hdpl.envs.rollout import run_expert_episode
    from lerobot_hdpl.envs.tomm import PALM_PAD_STIFFNESS_N_M, TommExpert

    def held_forces(env, seed):
        ep = run_expert_episode(env, seed=seed, options={"condition_index": 1})
        assert ep.outcome == "success"
        expert, states, actions = env.expert, np.asarray(ep.states), np.asarray(ep.actions)
        t_contact, t_settle = expert._squeeze_window
        held = range(int(expert.phase_steps["hold"]), int(expert.phase_steps["put_down"]))
        return expert, states, actions, (int(np.ceil(t_contact)), int(np.ceil(t_settle))), states[list(held)][:, [3, 8]]

    env = TommBoxLiftEnv(task="box_22cm", guarded_close=True, ease_grip=True, squeeze_by_force=True, render_mode=None)
    expert, states, actions, (first, last), forces = held_forces(env, seed=4)
    wanted = PALM_PAD_STIFFNESS_N_M * expert.squeeze_depth_m
    assert np.abs(np.median(forces, axis=0) - wanted).max() < 1.5, (forces, wanted)
    for k, sign in enumerate((1.0, -1.0)):  # left presses toward -y, right toward +y
        t = first + 3
        lateral = actions[t, 3 * k + 1] - expert.tremor[t + 1, 3 * k + 1]  # the command less the hand tremor
        planned_n = PALM_PAD_STIFFNESS_N_M * sign * (expert._touches[k][1] - expert.trajectories[k](t + 1)[1])
        press = np.clip(TommExpert.SQUEEZE_FORCE_GAIN * (planned_n - states[t, 5 * k + 3]) / PALM_PAD_STIFFNESS_N_M,
                        -TommExpert.SQUEEZE_FORCE_STEP_M, TommExpert.SQUEEZE_FORCE_STEP_M)
        assert lateral == pytest.approx(states[t, 5 * k + 1] - sign * press, abs=1e-5)

    robot = env.robot
    honest = robot.read_state
    def reads_4n_more(data):
        state = honest(data)
        state[[3, 8]] += np.where(state[[3, 8]] > 0.5, 4.0, 0.0)  # only while touching
        return state
    robot.read_state = reads_4n_more
    _, _, _, _, fooled = held_forces(env, seed=4)
    shortfall = np.median(forces, axis=0) - np.median(fooled - 4.0, axis=0)  # the real forces, unfooled minus fooled
    assert np.all((shortfall > 3.0) & (shortfall < 5.0)), shortfall
    env.close()
    with pytest.raises(ValueError, match="squeeze_by_force.*needs guarded_close"):
        TommBoxLiftEnv(task="box_22cm", squeeze_by_force=True, render_mode=None)


def test_squeeze_overpresses_are_sent_not_recorded_and_the_recorded_command_backs_off():
    """`squeeze_overpress_m`: both hands are pushed past their squeeze together, within the squeeze
    window and only in the command sent; the recorded commands are the regulator's, which back the
    hand off where the push left the palm's force over the wanted one, and nothing before the
    squeeze differs from the plain squeeze by force."""
    from lerobot_hdpl.envs.rollout import run_expert_episode
    from lerobot_hdpl.envs.tomm import TommExpert

    def episode(**kwargs):
        env = TommBoxLiftEnv(task="box_22cm", guarded_close=True, ease_grip=True, squeeze_by_force=True,
                             render_mode=None, **kwargs)
        ep = run_expert_episode(env, seed=4, options={"condition_index": 1})
        return env, ep

    pushed_env, pushed = episode(squeeze_overpress_m=0.015)
    plain_env, plain = episode()
    assert pushed.outcome == plain.outcome == "success"
    expert = pushed_env.expert
    pushes = np.array([expert.overpress(t) for t in range(len(pushed.actions))])
    lateral = pushes[:, [1, 4]]  # left hand's push toward -y, right's toward +y
    active = np.flatnonzero(np.abs(lateral).max(axis=1) > 0)
    first, last = expert._squeeze_window
    assert active.size >= TommExpert.SQUEEZE_OVERPRESSES and first <= active.min() and active.max() < last
    assert np.all(lateral[active, 0] < -0.0074) and np.all(lateral[active, 1] > 0.0074)  # both, 7.5-15 mm
    assert np.all(np.abs(lateral).max(axis=0) <= 0.015) and not pushes[:, [0, 2, 3, 5]].any()
    # the same plan and tremor: the push is drawn after them
    np.testing.assert_array_equal(expert.tremor, plain_env.expert.tremor)
    start = int(np.ceil(first))
    np.testing.assert_array_equal(np.asarray(pushed.actions)[:start], np.asarray(plain.actions)[:start])
    states, actions = np.asarray(pushed.states), np.asarray(pushed.actions)
    after = active[np.isin(active + 1, active, invert=True)] + 1  # the first step after each push
    forces = states[after][:, [3, 8]]
    assert forces.max() > np.asarray(plain.states)[:, [3, 8]].max() + 2.0  # pushed past the plain squeeze's force
    # where the push left a palm's force high, its recorded command backs away from the box
    back_off = np.stack([actions[after, 1] - states[after, 1], states[after, 6] - actions[after, 4]], axis=1)
    high = forces > 14.0
    assert high.any() and np.all(back_off[high] > 0.002), (forces, back_off)
    assert not plain_env.expert_overpress().any()
    for e in (pushed_env, plain_env):
        e.close()
    with pytest.raises(ValueError, match="squeeze_overpress_m.*needs squeeze_by_force"):
        TommBoxLiftEnv(task="box_22cm", guarded_close=True, squeeze_overpress_m=0.01, render_mode=None)
    for bad in (-0.001, 0.021, float("nan"), "deep"):
        with pytest.raises(ValueError, match="squeeze_overpress_m must"):
            TommBoxLiftEnv(task="box_22cm", guarded_close=True, squeeze_by_force=True, squeeze_overpress_m=bad,
                           render_mode=None)


@pytest.mark.parametrize(("hesitation", "guarded", "match"), [(-1, True, "within 0..10"), (11, True, "within 0..10"),
                                                            (float("nan"), True, "within"),
                                                            ("long", True, "a number of control steps"),
                                                            (5, False, "needs guarded_close")])
def test_a_bad_close_hesitation_is_refused_by_name(hesitation, guarded, match):
    with pytest.raises(ValueError, match=f"close_hesitation_steps.*{match}"):
        TommBoxLiftEnv(task="box_22cm", guarded_close=guarded, close_hesitation_steps=hesitation, render_mode=None)


def test_the_guarded_close_refinements_are_refused_where_the_demonstrator_has_none():
    """AIREC closes by touch too, but its hesitations and squeeze by force would need TOMM's palm sensors."""
    ENVS["airec"](task="cardboard", guarded_close=True, render_mode=None).close()
    for refinement in ({"close_hesitation_steps": 4.0}, {"squeeze_by_force": True}):
        with pytest.raises(ValueError, match="close_hesitation_steps, squeeze_by_force.*the airec demonstrator"):
            ENVS["airec"](task="cardboard", guarded_close=True, render_mode=None, **refinement)


def test_a_linear_keyframe_segment_keeps_a_steady_speed_and_a_bad_one_is_refused():
    from lerobot_hdpl.envs.expert import KeyframeTrajectory

    points = [np.zeros(1), np.ones(1), np.full(1, 3.0)]
    smooth = KeyframeTrajectory([0, 10, 20], points)
    steady = KeyframeTrajectory([0, 10, 20], points, linear_segments=(1,))
    np.testing.assert_allclose([steady(t)[0] for t in range(10, 21)], np.linspace(1.0, 3.0, 11))
    assert smooth(11)[0] < steady(11)[0] and smooth(5)[0] == steady(5)[0]  # minimum jerk starts slow
    with pytest.raises(ValueError, match="linear segments must be in 0..1"):
        KeyframeTrajectory([0, 10, 20], points, linear_segments=(2,))


def test_position_jitter_places_the_box_within_it_around_its_mark():
    """The box stands within `position_jitter_m` of its table mark on each axis, and a wider jitter
    spreads it past the default's 5 mm (what `collect --placement-jitter-mm` records with)."""
    starts = {}
    for jitter in (0.005, 0.03):
        env = TommBoxLiftEnv(task="box_22cm", position_jitter_m=jitter, render_mode=None)
        offsets = []
        for seed in range(12):
            env.reset(seed=seed)
            offsets.append(env.box_start_pos[:2] - np.asarray(env.condition.position))
        env.close()
        starts[jitter] = np.abs(np.asarray(offsets))
    assert starts[0.005].max() <= 0.005 + 1e-9
    assert starts[0.03].max() <= 0.03 + 1e-9 and starts[0.03].max() > 0.01


@pytest.mark.parametrize(("jitter", "match"), [(-0.01, "within 0..0.05"), (0.06, "within 0..0.05"),
                                              (float("nan"), "within"), ("wide", "a number of metres")])
def test_a_bad_position_jitter_is_refused_by_name(jitter, match):
    with pytest.raises(ValueError, match=f"position_jitter_m.*{match}"):
        TommBoxLiftEnv(task="box_22cm", position_jitter_m=jitter, render_mode=None)


def test_the_expert_rollout_cli_builds_the_demonstrator_collect_would_record(monkeypatch, capsys):
    """`python -m lerobot_hdpl.envs.rollout` takes collect's demonstrator flags: a recipe's settings
    reach the env in metres, and a flag the robot's demonstrator has not is refused by name."""
    from collections import Counter

    from lerobot_hdpl.envs import rollout

    seen = {}

    def fake_outcomes(env, seeds, jitter_std=0.0, command_noise=0.0):
        base = env.unwrapped
        seen.update(squeeze=base.squeeze_depth_m, jitter=base.position_jitter_m, guarded=base.guarded_close,
                    eased=base.ease_grip, noise=command_noise, seeds=list(seeds))
        return Counter(success=2, fall=1)

    monkeypatch.setattr(rollout, "expert_outcomes", fake_outcomes)
    rollout.main(["--robot", "airec", "--task", "cardboard", "--seeds", "3", "--guarded-close", "--ease-grip",
                  "--squeeze-depth-mm", "30", "40", "--placement-jitter-mm", "15", "--command-noise", "0.01"])
    assert seen["squeeze"] == pytest.approx((0.03, 0.04)) and seen["jitter"] == pytest.approx(0.015)
    assert seen["guarded"] and seen["eased"] and seen["noise"] == 0.01 and seen["seeds"] == [0, 1, 2]
    assert "success 2, fall 1, fail 0; success 67%" in capsys.readouterr().out

    with pytest.raises(SystemExit):
        rollout.main(["--robot", "airec", "--guarded-close", "--squeeze-by-force"])
    error = capsys.readouterr().err
    assert "squeeze_by_force" in error and "TOMM's only" in error
    with pytest.raises(SystemExit):
        rollout.main(["--robot", "tomm", "--squeeze-depth-mm", "40", "30"])
    assert "--squeeze-depth-mm" in capsys.readouterr().err

"""The box-lifting task on TOMM: skin sensing, outcome classes from constructed episodes, the expert."""

import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401
from lerobot_hdpl.envs import conditions
from lerobot_hdpl.envs.rollout import run_expert_episode
from lerobot_hdpl.envs.task import LIFT_MIN_M
from lerobot_hdpl.envs.tomm import FORCE_LIMIT_N, PROXIMITY_RANGE_M, TommBoxLiftEnv

LEFT_FORCE, LEFT_PROX, RIGHT_FORCE, RIGHT_PROX = 3, 4, 8, 9


def _hold(env):
    """The command that keeps both hands where they are."""
    return env._command.astype(np.float32)


def _approach(env, inward_m, steps=30):
    """Move both hands straight towards their box faces, ending `inward_m` inside each face."""
    env.reset(seed=0, options={"condition_index": 1})
    c = env.condition
    box = env.box_pos
    side_y = box[1] + c.width_m / 2
    starts = [np.array([box[0], box[1] + s * (c.width_m / 2 + 0.16), box[2]]) for s in (1, -1)]
    cmd = _hold(env)
    for t in range(20):  # go to 16 cm outside the faces
        cmd[:] = np.concatenate(starts)
        obs, *_ = env.step(cmd)
    readings = []
    for t in range(steps):
        frac = (t + 1) / steps * (0.16 + inward_m)
        cmd[:] = np.concatenate([starts[0] - [0, frac, 0], starts[1] + [0, frac, 0]])
        obs, _, term, _, info = env.step(cmd)
        readings.append((obs["agent_pos"][1] - side_y, obs["agent_pos"][LEFT_FORCE], obs["agent_pos"][LEFT_PROX], info))
        if term:
            break
    return readings


def test_proximity_falls_on_approach_and_force_rises_on_contact():
    readings = _approach(env := TommBoxLiftEnv(task="box_26cm", position_jitter_m=0.0), inward_m=0.02)
    gap = np.array([r[0] for r in readings])
    force = np.array([r[1] for r in readings])
    prox = np.array([r[2] for r in readings])
    far = gap > PROXIMITY_RANGE_M + 0.005
    assert far.sum() >= 2 and np.all(prox[far] == pytest.approx(PROXIMITY_RANGE_M)), "saturated far away"
    approaching = (gap < PROXIMITY_RANGE_M - 0.005) & (gap > 0.01)
    np.testing.assert_allclose(prox[approaching], gap[approaching], atol=0.004)  # distance along the normal
    assert approaching.sum() >= 5
    assert np.all(np.diff(prox[approaching]) < 0), "proximity falls as the palm approaches"
    assert np.all(force[gap > 0.01] < 0.05), "no force before contact"
    assert prox[-1] < 0.003, "touching: near-zero distance"
    assert force[-1] > 5.0, "pressing 2 cm into the box gives several newtons"
    pressing = gap < -0.003
    assert pressing.sum() >= 3
    assert np.all(np.diff(force[pressing]) > -0.2), "force rises as the palm presses in"
    assert force[pressing][-1] > force[pressing][0] + 2.0
    env.close()


def test_over_squeeze_gives_force_error():
    env = TommBoxLiftEnv(task="box_26cm", position_jitter_m=0.0)
    readings = _approach(env, inward_m=0.08)
    info = readings[-1][3]
    assert info["outcome"] == "force_error"
    assert info["max_force_n"] > FORCE_LIMIT_N
    assert "exceeded the limit" in info["end_reason"]
    # The controller stopped: the episode is over and further commands change nothing.
    obs, _, term, _, info2 = env.step(_hold(env))
    assert term and info2["outcome"] == "force_error"
    env.close()


def test_expert_with_too_deep_squeeze_gives_force_error():
    env = TommBoxLiftEnv(task="box_32cm")
    env.reset(seed=2)
    for traj in env.expert.trajectories:  # push both hands 8 cm past the faces at the squeeze keyframes
        out = np.sign(traj.values[3][1] - traj.values[4][1])
        traj.values[4:10, 1] -= out * 0.08
    while True:
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    assert info["outcome"] == "force_error" and term and not trunc
    assert info["step"] < 100
    env.close()


def test_missing_the_box_gives_fail():
    env = TommBoxLiftEnv(task="box_22cm")
    env.reset(seed=1)
    for traj in env.expert.trajectories:  # same motion, 25 cm too high: the hands close on air
        traj.values[2:11, 2] += 0.25
    while True:
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    assert trunc and info["outcome"] == "fail"
    assert info["both_grasped"] is False and info["is_success"] is False
    assert "never grasped" in info["end_reason"]
    env.close()


def test_one_hand_only_gives_fail():
    env = TommBoxLiftEnv(task="box_26cm")
    env.reset(seed=0)
    left, right = env.expert.trajectories
    right.values[:] = right.values[0]  # the right arm never moves
    left.values[6:10] = left.values[5]  # the left hand presses, does not lift, then lets go
    while True:
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    assert info["outcome"] == "fail" and not info["both_grasped"]
    env.close()


def test_opening_the_hands_in_the_air_is_a_drop_reported_as_fail_on_tomm():
    """TOMM has no `fall` class (paper Table I): a drop after a two-hand grasp ends the episode as fail."""
    env = TommBoxLiftEnv(task="box_26cm")
    env.reset(seed=0)
    dropped = False
    while True:
        action = env.expert_action()
        if env.unwrapped._monitor.lifted and env.box_pos[2] > env.box_start_pos[2] + 0.06:
            action[1] += 0.08  # open both hands in the air
            action[4] -= 0.08
        _, _, term, trunc, info = env.step(action)
        if term or trunc:
            dropped = term
            break
    assert dropped and info["outcome"] == "fail"
    assert info["both_grasped"] and info["lifted"]
    assert "dropped" in info["end_reason"]
    env.close()


def _monitor_after(rises_and_holds, outcome_names=("success", "fall", "fail")):
    """An EpisodeMonitor fed one control step per (box height above its start in m, held by both
    hands), the box at rest between the checks, as a drop from low lands between two of them."""
    from lerobot_hdpl.envs.task import EpisodeMonitor

    start = np.array([0.5, 0.0, 0.1])
    monitor = EpisodeMonitor(outcome_names, start)
    for rise, held in rises_and_holds:
        monitor.update(start + [0, 0, rise], np.zeros(3), np.full(2, 5.0 if held else 0.0))
    monitor.finish(start + [0, 0, rises_and_holds[-1][0]], 1.0)
    return monitor


def test_a_box_that_lands_between_two_checks_after_a_let_go_in_the_air_is_dropped():
    lift = [(0.0, True)] + [(0.01 * k, True) for k in range(1, 5)]  # up to 4 cm, held
    dropped = _monitor_after(lift + [(0.0, False)] * 5)
    assert dropped.outcome == "fall" and "dropped" in dropped.end_reason
    assert dropped.end_reason.endswith("from 4.0 cm up")  # the height it was let go from, not 0 where it landed
    assert _monitor_after(lift + [(0.0, False)] * 5, ("success", "force_error", "fail")).outcome == "fail"  # TOMM
    # Put down held, 8 mm per step, then let go on the table: put back.
    put_down = lift + [(0.032, True), (0.024, True), (0.016, True), (0.008, True), (0.002, True), (0.002, False)]
    assert _monitor_after(put_down).outcome == "success"
    # ... or let go 1.2 cm up, no higher than a box may rest at the end: put back too.
    assert _monitor_after(put_down[:-3] + [(0.012, True), (0.0, False)]).outcome == "success"
    # Let go 2.4 cm up, higher than that: dropped.
    assert _monitor_after(put_down[:-4] + [(0.024, True), (0.0, False)]).outcome == "fall"
    # A hand that loses its grip for a step in the air while the box stays up is not a drop.
    flicker = lift + [(0.04, False), (0.04, True)] + put_down[5:]
    assert _monitor_after(flicker).outcome == "success"


def test_not_putting_back_gives_fail():
    env = TommBoxLiftEnv(task="box_26cm")
    env.reset(seed=0)
    for traj in env.expert.trajectories:  # put the box down 12 cm further forward
        traj.values[8:, 0] += 0.12
    while True:
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    assert info["outcome"] == "fail" and info["lifted"]
    assert "not put back" in info["end_reason"]
    assert 0.10 < info["box_offset_m"] < 0.14  # where it was put down, 12 cm further forward
    env.close()


def test_expert_episode_success_and_variety():
    env = TommBoxLiftEnv(task="box_26cm")
    eps = [run_expert_episode(env, seed) for seed in (0, 3)]
    for ep in eps:
        assert ep.outcome == "success" and ep.steps == 180
        assert ep.info["is_success"] and ep.info["both_grasped"] and ep.info["lifted"]
        states = np.stack(ep.states)
        assert states[:, LEFT_FORCE].max() > 3 and states[:, RIGHT_FORCE].max() > 3
        assert states[:, LEFT_FORCE].max() < FORCE_LIMIT_N
        assert states[:, LEFT_PROX].min() < 0.005 and states[0, LEFT_PROX] == pytest.approx(PROXIMITY_RANGE_M)
    # Same condition and position, different demonstration (timing, lift height, squeeze).
    a, b = (np.stack(ep.states) for ep in eps)
    assert np.abs(a[:, 2].max() - b[:, 2].max()) > 0.003 or np.abs(a - b).max() > 0.02
    lift = [np.stack(ep.states)[:, 2].max() - np.stack(ep.states)[0, 2] for ep in eps]
    assert all(h > LIFT_MIN_M for h in lift)
    env.close()


def _success_rate(task, seeds):
    env = TommBoxLiftEnv(task=task)
    outcomes = [run_expert_episode(env, s).outcome for s in seeds]
    env.close()
    return outcomes.count("success") / len(outcomes), outcomes


@pytest.mark.parametrize("task", ["box_26cm", "box_32cm", "box_22cm"])
def test_expert_succeeds_on_every_position_quick(task):
    rate, outcomes = _success_rate(task, range(len(conditions("tomm", task))))
    assert rate == 1.0, outcomes


@pytest.mark.slow
@pytest.mark.parametrize("task", ["box_26cm", "box_32cm", "box_22cm"])
def test_expert_success_rate_at_least_95_percent(task):
    rate, outcomes = _success_rate(task, range(21))  # 7 seeds per table position
    assert rate >= 0.95, outcomes


def test_box_friction_governs_the_grasp():
    """The palm pads defer to the box's friction: a slippery box slips out of the expert's squeeze."""
    env = TommBoxLiftEnv(task="box_26cm", box_friction=0.1)
    env.reset(seed=0)
    for _ in range(60):  # into the squeeze
        env.step(env.expert_action())
    d, m = env.data, env.model
    pad_box = [
        d.contact.friction[i][0]
        for i in range(d.ncon)
        if {m.geom(d.contact.geom[i][0]).name, m.geom(d.contact.geom[i][1]).name} == {"left_palm_pad", "box_geom"}
    ]
    assert pad_box and np.allclose(pad_box, 0.1)
    while True:
        _, _, term, trunc, info = env.step(env.expert_action())
        if term or trunc:
            break
    # Never lifted; then the hands come down on the box's top edges, which stops the controller.
    assert info["outcome"] in ("fail", "force_error") and not info["lifted"] and not info["is_success"]
    env.close()


def test_expert_handles_free_box_parameters():
    """Box kwargs outside the named conditions (size, mass, place, a small yaw): the expert adapts."""
    rng = np.random.default_rng(1)
    for seed in range(6):
        kwargs = dict(
            box_width=rng.uniform(0.2, 0.36), box_depth=rng.uniform(0.15, 0.25), box_height=rng.uniform(0.12, 0.2),
            box_mass=rng.uniform(0.2, 0.6), box_position=(rng.uniform(0.5, 0.62), rng.uniform(-0.08, 0.08)),
            box_yaw_deg=rng.uniform(-10, 10),
        )
        env = TommBoxLiftEnv(task="box_26cm", **kwargs)
        ep = run_expert_episode(env, seed)
        env.close()
        assert ep.outcome == "success", (kwargs, ep.info["end_reason"])

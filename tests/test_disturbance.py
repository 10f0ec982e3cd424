"""The sideways push of experiments/disturbance.py: when it is on, what it measures, and that the
scripted demonstrators (absolute joint / hand targets) bring a pushed box back."""

import numpy as np
import pytest

from lerobot_hdpl.envs.registry import ENVS
from lerobot_hdpl.envs.rollout import run_expert_episode
from lerobot_hdpl.experiments.disturbance import PUSH_FORCE_N, SidePush


class _FakeEnv:
    """Just what SidePush reads and writes: box positions, the lifted flag and the pushes."""

    def __init__(self, ys: list[float], lifted_from: int | None):
        self.ys, self.lifted_from, self.step = ys, lifted_from, 0
        self.box_start_pos = np.array([0.5, 0.1, 0.2])
        self.forces: list[float] = []

    @property
    def box_pos(self):
        return np.array([0.5, 0.1 + self.ys[self.step], 0.2])

    @property
    def lifted(self):
        return self.lifted_from is not None and self.step >= self.lifted_from

    def push_box(self, force):
        self.forces.append(force[1])


def _drive(push: SidePush, env: _FakeEnv) -> None:
    for env.step in range(len(env.ys)):
        push(env)


def test_the_push_starts_after_the_lift_lasts_its_steps_and_measures_what_is_left():
    ys = [0.0] * 13 + [0.0, 0.01, 0.02, 0.03] + [0.03] * 4 + [0.01] * 10
    env = _FakeEnv(ys, lifted_from=10)
    push = SidePush(force_n=40.0, start_after_lift=3, steps=4)
    _drive(push, env)
    assert push.lift_step == 10 and push.push_end == 17
    assert [i for i, f in enumerate(env.forces) if f] == [13, 14, 15, 16]
    assert set(env.forces) == {0.0, 40.0}
    moved, left = push.displacement(steps_after=10)
    assert moved == pytest.approx(0.03) and left == pytest.approx(0.01)
    assert push.summary(steps_after=10) == "pushed +3.0 cm, +1.0 cm left 10 steps later"
    assert push.displacement(steps_after=20)[1] is None  # past the episode's end

    dropped = SidePush(force_n=40.0)
    _drive(dropped, _FakeEnv(ys[:15], lifted_from=10))  # the episode ends during the push
    assert dropped.displacement() is None and dropped.summary() == "the episode ended during the push"


def test_an_episode_that_never_lifts_is_never_pushed():
    env = _FakeEnv([0.0] * 30, lifted_from=None)
    push = SidePush(force_n=40.0)
    _drive(push, env)
    assert push.lift_step is None and not any(env.forces)
    assert push.displacement() is None and push.summary() == "never lifted: not pushed"


@pytest.mark.parametrize("robot, task", [("airec", "blue"), ("tomm", "box_26cm")])
def test_the_demonstrator_brings_a_pushed_box_back_and_reset_clears_the_push(robot, task):
    env = ENVS[robot](task=task)
    try:
        push = SidePush(PUSH_FORCE_N[robot])
        episode = run_expert_episode(env, seed=1000, on_step=push)
        moved, left = push.displacement(steps_after=10)
        assert moved > 0.008, f"a {push.force_n} N push should move the held box (moved {moved * 100:.2f} cm)"
        assert abs(left) < 0.2 * moved, f"{left * 100:.2f} cm of the {moved * 100:.2f} cm push is left"
        assert episode.outcome == "success"
        env.unwrapped.push_box((0.0, 40.0, 0.0))
        env.reset(seed=1001)
        assert not env.unwrapped.data.xfrc_applied.any()
    finally:
        env.close()

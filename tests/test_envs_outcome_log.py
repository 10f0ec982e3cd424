"""The env's outcome log: what `lerobot-hdpl reproduce` reads beside lerobot-eval's eval_info.json."""

import json

import gymnasium as gym
import numpy as np

import lerobot_hdpl  # noqa: F401  (registers the gym ids)
from lerobot_hdpl.envs.configs import TommEnv


def _run_episode(env, seed, policy):
    obs, info = env.reset(seed=seed)
    done = False
    while not done:
        obs, _, terminated, truncated, info = env.step(policy(env, obs))
        done = terminated or truncated
    return info


def _expert(env, obs):
    return env.unwrapped.expert_action()


def _hold_hands_still(env, obs):
    state = obs["agent_pos"]
    return np.concatenate([state[0:3], state[5:8]]).astype(np.float32)


def test_each_finished_episode_is_logged_once_with_its_seed_and_outcome(tmp_path):
    log = tmp_path / "outcomes.jsonl"
    env = gym.make("lerobot_hdpl/TommBoxLift-v0", task="box_22cm", outcome_log=str(log))
    expert_info = _run_episode(env, 4, _expert)
    still_info = _run_episode(env, 5, _hold_hands_still)
    env.step(_hold_hands_still(env, env.unwrapped._observe()))  # stepping a finished episode logs nothing more
    records = [json.loads(line) for line in log.read_text().splitlines()]
    assert [r["seed"] for r in records] == [4, 5]
    assert records[0]["outcome"] == expert_info["outcome"] == "success"
    assert records[0]["both_reached"] is True and records[0]["condition"]["width_m"] == 0.22
    # Hands that never move never reach the box: Table I's reach count must not count them.
    assert records[1]["outcome"] == still_info["outcome"] == "fail"
    assert records[1]["both_reached"] is False and still_info["both_reached"] is False
    # How high and how far: the demonstrator lifts the box and puts it back where it was; still hands do neither.
    assert records[0]["max_lift_m"] > 0.05 and records[0]["box_offset_m"] < 0.01
    assert records[1]["max_lift_m"] == 0.0 and records[1]["box_offset_m"] < 0.001
    # The log follows the episode's last info, less the per-step clamp flag.
    assert set(records[1]) == {"seed", "task"} | (set(still_info) - {"action_clamped"})
    assert records[1]["end_reason"] == still_info["end_reason"] and records[1]["unstable"] is False


def test_env_config_passes_the_log_path_to_the_env(tmp_path):
    cfg = TommEnv(task="box_22cm", outcome_log=str(tmp_path / "o.jsonl"))
    assert cfg.gym_kwargs["outcome_log"] == str(tmp_path / "o.jsonl")
    assert "outcome_log" not in TommEnv(task="box_22cm").gym_kwargs

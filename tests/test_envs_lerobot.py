"""The envs through LeRobot: env types, features, make_env, and lerobot-eval's own eval loop."""

import numpy as np
import pytest
import torch
from torch import nn

import lerobot_hdpl  # noqa: F401
from lerobot.envs.configs import EnvConfig
from lerobot.envs.factory import make_env, make_env_config
from lerobot.envs.utils import env_to_policy_features
from lerobot.processor import PolicyProcessorPipeline


def test_env_types_registered():
    known = EnvConfig.get_known_choices()
    assert "tomm" in known and "airec" in known


def test_tomm_features_map_to_policy_keys():
    cfg = make_env_config("tomm", task="box_22cm")
    assert cfg.gym_id == "lerobot_hdpl/TommBoxLift-v0"
    assert cfg.fps == 10 and cfg.episode_length == 180
    feats = env_to_policy_features(cfg)
    assert feats["observation.images.left"].shape == (3, 64, 64)
    assert feats["observation.images.right"].shape == (3, 64, 64)
    assert feats["observation.state"].shape == (10,)
    assert feats["action"].shape == (6,)
    assert cfg.gym_kwargs["task"] == "box_22cm"


def test_box_overrides_pass_through_the_config():
    cfg = make_env_config("tomm", task="box_26cm", box_width=0.28, box_position=[0.6, 0.0])
    envs = make_env(cfg, n_envs=1)
    vec = envs["tomm"][0]
    vec.reset(seed=0)
    base = vec.envs[0].unwrapped
    assert base.model.geom_size[base.model.geom("box_geom").id][1] == pytest.approx(0.14)
    vec.close()


class _ExpertPolicy(nn.Module):
    """Stands in for a trained policy: asks each sub-env for the scripted expert's command."""

    def __init__(self, vec):
        super().__init__()
        self.vec = vec
        self.dummy = nn.Parameter(torch.zeros(1))

    def reset(self):
        pass

    def select_action(self, batch):
        assert batch["observation.images.left"].shape[1:] == (3, 64, 64)
        assert batch["observation.state"].shape[1:] == (10,)
        return torch.from_numpy(np.stack(self.vec.call("expert_action")))


def test_lerobot_eval_rollout_reads_success():
    from lerobot.scripts.lerobot_eval import rollout

    cfg = make_env_config("tomm", task="box_22cm")
    vec = make_env(cfg, n_envs=2)["tomm"][0]
    from lerobot.processor.converters import policy_action_to_transition, transition_to_policy_action

    env_pre, env_post = cfg.get_env_processors()
    pre = PolicyProcessorPipeline(steps=[])
    post = PolicyProcessorPipeline(
        steps=[], to_transition=policy_action_to_transition, to_output=transition_to_policy_action
    )
    out = rollout(vec, _ExpertPolicy(vec), env_pre, env_post, pre, post, seeds=[0, 1])
    assert out["action"].shape == (2, 180, 6)
    assert out["done"][:, -1].all()
    assert out["success"][:, -1].all(), "lerobot-eval must read is_success from final_info"
    vec.close()

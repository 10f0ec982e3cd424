"""Synthetic TOMM-shaped features, configs and batches for tests and benchmarks (no dataset needed)."""

from __future__ import annotations

import torch
from lerobot.configs import FeatureType, PolicyFeature

IMG = (3, 64, 64)


def features(state_dim: int = 10, action_dim: int = 6, image=IMG):
    inputs = {
        "observation.images.left": PolicyFeature(FeatureType.VISUAL, image),
        "observation.images.right": PolicyFeature(FeatureType.VISUAL, image),
        "observation.state": PolicyFeature(FeatureType.STATE, (state_dim,)),
    }
    outputs = {"action": PolicyFeature(FeatureType.ACTION, (action_dim,))}
    return inputs, outputs


def make_config(kind: str = "hierarchical_sarnn", state_dim: int = 10, action_dim: int = 6, image=IMG, **kw):
    from lerobot_hdpl.policies import HierarchicalSarnnConfig, SingleSarnnConfig

    cls = {"hierarchical_sarnn": HierarchicalSarnnConfig, "single_sarnn": SingleSarnnConfig}[kind]
    inputs, outputs = features(state_dim, action_dim, image)
    kw.setdefault("device", "cpu")
    kw.setdefault("input_features", inputs)
    kw.setdefault("output_features", outputs)
    return cls(**kw)


def make_policy(kind: str = "hierarchical_sarnn", **kw):
    from lerobot_hdpl.policies.hierarchical_sarnn.modeling_hierarchical_sarnn import HierarchicalSarnnPolicy
    from lerobot_hdpl.policies.single_sarnn.modeling_single_sarnn import SingleSarnnPolicy

    cls = {"hierarchical_sarnn": HierarchicalSarnnPolicy, "single_sarnn": SingleSarnnPolicy}[kind]
    return cls(make_config(kind, **kw))


def sequence_batch(b=2, t=6, state_dim=10, action_dim=6, image=IMG, seed=0):
    g = torch.Generator().manual_seed(seed)
    return {
        "observation.images.left": torch.rand(b, t, *image, generator=g),
        "observation.images.right": torch.rand(b, t, *image, generator=g),
        "observation.state": torch.rand(b, t, state_dim, generator=g) * 2 - 1,
        "action": torch.rand(b, t, action_dim, generator=g) * 2 - 1,
        "observation.state_is_pad": torch.zeros(b, t, dtype=torch.bool),
        "action_is_pad": torch.zeros(b, t, dtype=torch.bool),
    }


def step_batch(seq: dict, t: int) -> dict:
    return {
        k: seq[k][:, t] for k in ("observation.images.left", "observation.images.right", "observation.state")
    }

"""Pre/post-processing shared by both SARNN policies: LeRobot's stock pipeline, nothing else.

Pre: rename -> add batch dim -> device -> normalize (state and action MIN_MAX to [-1, 1], images
left as float [0, 1]). Post: unnormalize -> cpu. The model maps [-1, 1] to the paper's [0, 1]
itself (`lerobot_hdpl.policies.sarnn.core.to_unit_range`), so checkpoints carry only stock steps.
"""

from __future__ import annotations

from typing import Any

import torch
from lerobot.processor import PolicyAction, PolicyProcessorPipeline, make_default_pre_post_processors

from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase


def make_sarnn_pre_post_processors(
    config: SarnnConfigBase,
    dataset_stats: dict[str, dict[str, torch.Tensor]] | None = None,
) -> tuple[
    PolicyProcessorPipeline[dict[str, Any], dict[str, Any]],
    PolicyProcessorPipeline[PolicyAction, PolicyAction],
]:
    return make_default_pre_post_processors(config, dataset_stats, normalizer_device=config.device)

"""Processors of `hierarchical_sarnn` (found by LeRobot by this module's and function's names)."""

from lerobot_hdpl.policies.sarnn.processor import make_sarnn_pre_post_processors

from .configuration_hierarchical_sarnn import HierarchicalSarnnConfig


def make_hierarchical_sarnn_pre_post_processors(config: HierarchicalSarnnConfig, dataset_stats=None):
    """Stock LeRobot normalization pipelines; see `lerobot_hdpl.policies.sarnn.processor`."""
    return make_sarnn_pre_post_processors(config, dataset_stats)

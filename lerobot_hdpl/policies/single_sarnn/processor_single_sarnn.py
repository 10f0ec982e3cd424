"""Processors of `single_sarnn` (found by LeRobot by this module's and function's names)."""

from lerobot_hdpl.policies.sarnn.processor import make_sarnn_pre_post_processors

from .configuration_single_sarnn import SingleSarnnConfig


def make_single_sarnn_pre_post_processors(config: SingleSarnnConfig, dataset_stats=None):
    """Stock LeRobot normalization pipelines; see `lerobot_hdpl.policies.sarnn.processor`."""
    return make_sarnn_pre_post_processors(config, dataset_stats)

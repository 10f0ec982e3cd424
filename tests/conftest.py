"""Shared test fixtures."""

import pytest


@pytest.fixture(autouse=True)
def _isolated_sim_robot_registry():
    """Each test starts with no connected sim robot: a robot some earlier test left connected
    (for instance one that failed before its `disconnect()`) must not answer another test's
    teleoperator lookup."""
    from lerobot_hdpl.robots import sim_registry

    before = dict(sim_registry._ROBOTS)
    sim_registry._ROBOTS.clear()
    yield
    leftover = dict(sim_registry._ROBOTS)
    sim_registry._ROBOTS.clear()
    sim_registry._ROBOTS.update(before)
    for robot in leftover.values():
        try:
            robot.disconnect()
        except Exception:  # already half torn down; the registry entry is gone either way
            pass


@pytest.fixture(scope="session")
def untrained_tomm_checkpoint():
    """A maker of untrained hierarchical_sarnn checkpoints: `make(folder)` collects one TOMM episode
    into `folder/ds` and saves a policy and processors built on its statistics into
    `folder/policy`; returns (checkpoint, dataset root). `make(folder, "single_sarnn")` saves that
    policy into `folder/single_sarnn`, on the same episode when the folder has it."""

    def make(folder, policy_type="hierarchical_sarnn"):
        from lerobot.configs.policies import PreTrainedConfig
        from lerobot.datasets import LeRobotDatasetMetadata
        from lerobot.policies.factory import make_policy, make_pre_post_processors

        from lerobot_hdpl import cli
        from lerobot_hdpl.datasets import collect

        root = folder / "ds"
        if not root.exists():
            assert cli.main(["collect", "--robot", "tomm", "--root", str(root), "--episodes", "1", "--storage", "png",
                             "--no-progress"]) == 0
        meta = LeRobotDatasetMetadata(collect.default_repo_id("tomm"), root=root)
        cfg = PreTrainedConfig.get_choice_class(policy_type)(device="cpu")
        ckpt = folder / ("policy" if policy_type == "hierarchical_sarnn" else policy_type)
        for part in (make_policy(cfg, ds_meta=meta), *make_pre_post_processors(cfg, dataset_stats=meta.stats)):
            part.save_pretrained(ckpt)
        return ckpt, root

    return make

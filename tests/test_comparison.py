"""The four-policy comparison table and the baselines' flags (the end-to-end run is in test_reproduce)."""

import json

import cv2
import numpy as np
import pytest

from lerobot_hdpl.experiments.baselines import BASELINE_POLICIES, baseline_train_arguments
from lerobot_hdpl.experiments.budgets import BUDGETS
from lerobot_hdpl.experiments.comparison import (
    PolicyProfile,
    comparison_chart,
    comparison_markdown,
    comparison_rows,
    write_comparison,
)
from lerobot_hdpl.experiments.plots import OUTCOME_COLOURS
from lerobot_hdpl.experiments.tables import TEST_TASKS, ConditionResult


def _profile(name, parameters):
    return PolicyProfile(name, parameters, latency_p50_ms=1.5, latency_p99_ms=40.0, latency_mean_ms=3.25, steps_timed=151)


def test_rows_join_each_policys_profile_training_time_and_outcomes_per_condition(tmp_path):
    results = [
        ConditionResult("airec", "hierarchical_sarnn", "untrained", ["success", "fall", "fail"], [True, True, False]),
        ConditionResult("airec", "hierarchical_sarnn", "blue", ["success", "success", "fail"], [True, True, True],
                        lifted=[True, True, False]),
        ConditionResult("airec", "act", "untrained", ["fail", "fail", "fall"], [False, False, True]),
    ]
    profiles = {"hierarchical_sarnn": _profile("hierarchical_sarnn", 84_514), "act": _profile("act", 51_584_908)}
    rows = comparison_rows(results, profiles, {"hierarchical_sarnn": 2594.0, "act": None})

    assert [r["policy"] for r in rows] == ["hierarchical_sarnn", "act"]
    hier, act = rows
    assert hier["conditions"]["blue"] == {"success": 2, "fall": 0, "fail": 1, "trials": 3, "both_reached": 3, "lifted": 2}
    assert (hier["success_total"], hier["trials_total"]) == (3, 6)
    assert (act["success_total"], act["trials_total"], act["train_s"]) == (0, 3, None)

    table = comparison_markdown("airec", rows, TEST_TASKS["airec"])
    lines = table.splitlines()
    assert lines[0].startswith("| policy | parameters | training time |") and "blue (success / fall / fail)" in lines[0]
    assert lines[2] == ("| hierarchical_sarnn | 0.08M | 43 min | 1.50 / 40.00 / 3.25 | 1 / 1 / 1 of 3, 0 lifted | n/a "
                        "| 2 / 0 / 1 of 3, 2 lifted | n/a | 3/6 |")
    assert lines[3].startswith("| act | 51.58M | n/a |") and lines[3].endswith("| 0/3 |")
    # A run resumed after an interruption says which steps its time covers.
    resumed = comparison_rows(results, profiles, {"hierarchical_sarnn": 1791.6}, {"hierarchical_sarnn": 1500})
    assert comparison_markdown("airec", resumed, TEST_TASKS["airec"]).splitlines()[2].startswith(
        "| hierarchical_sarnn | 0.08M | 30 min (from step 1500) |")

    md_path, json_path, png_path = write_comparison("airec", rows, TEST_TASKS["airec"], tmp_path)
    assert md_path.read_text() == table
    assert json.loads(json_path.read_text())["rows"][0]["parameters"] == 84_514
    assert cv2.imread(str(png_path)).shape == (340, 720, 3)


def test_chart_bars_are_split_into_the_outcome_classes_in_proportion():
    rows = [
        {"policy": "act", "conditions": {"x": {"success": 2, "fall": 1, "fail": 1, "trials": 4}}},
        {"policy": "diffusion", "conditions": {}},  # no row for x: no bar
    ]
    image = comparison_chart("airec", rows, ("x",))
    plot = image[:, :-190]  # the legend's swatches sit right of the plot
    is_success = np.all(plot == np.array(OUTCOME_COLOURS["success"], np.uint8), axis=-1)
    bar_column = plot[:, int(is_success.sum(0).argmax())]  # one pixel column through the bar
    heights = {name: int(np.all(bar_column == np.array(OUTCOME_COLOURS[name], np.uint8), axis=-1).sum())
               for name in ("success", "fall", "fail")}
    assert abs(heights["success"] - 2 * heights["fall"]) <= 1 and abs(heights["fall"] - heights["fail"]) <= 1
    assert heights["fall"] > 10


def test_baselines_train_offline_with_a_10_hz_chunk_and_their_own_budget():
    budget = BUDGETS["full"]
    act = baseline_train_arguments("act", budget)
    diffusion = baseline_train_arguments("diffusion", budget)
    for flags in (act, diffusion):
        # No ImageNet download at run time, and the local dataset read offline.
        assert "--policy.pretrained_backbone_weights=null" in flags and "--dataset.revision=main" in flags
    assert "--policy.chunk_size=20" in act and "--policy.num_inference_steps=10" in diffusion
    assert set(BASELINE_POLICIES) == {"act", "diffusion"}
    assert budget.baseline_batch_size == 8 and BUDGETS["quick"].baseline_steps < budget.baseline_steps
    # The reported budget keeps LeRobot's architectures; only the smoke test shrinks them.
    assert not any("dim_model" in f or "[32,64,128]" in f for f in act + diffusion)
    assert "--policy.dim_model=64" in baseline_train_arguments("act", BUDGETS["quick"])
    with pytest.raises(ValueError, match="unknown baseline policy 'vqbet'"):
        baseline_train_arguments("vqbet", budget)

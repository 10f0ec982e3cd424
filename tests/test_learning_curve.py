"""Closed-loop learning curves: which saves are evaluated, how, and what the chart shows."""

import json

import numpy as np
import pytest

import lerobot_hdpl.experiments.learning_curve as learning_curve
from lerobot_hdpl.experiments.learning_curve import CurvePoint, curve_chart, evaluate_curve, pick_save, write_learning_curve
from lerobot_hdpl.experiments.plots import PALETTE
from lerobot_hdpl.experiments.tables import ConditionResult


def _run(tmp_path, steps, last):
    run = tmp_path / "train" / "hierarchical_sarnn"
    for step in steps:
        (run / "checkpoints" / f"{step:06d}" / "pretrained_model").mkdir(parents=True)
    (run / "checkpoints" / "last").symlink_to(f"{last:06d}")
    return run


def test_every_save_is_evaluated_on_every_condition_and_the_final_one_reuses_the_table(tmp_path, monkeypatch):
    run = _run(tmp_path, (250, 1000, 500, 750), last=1000)
    calls = []

    def fake_evaluate(checkpoint, robot, policy, task, trials, seed, output_dir, quiet=False, policy_overrides=None):
        assert policy_overrides == {"measured_input_weight": 0.8}  # the table's inference settings
        calls.append((checkpoint.parent.name, task, trials, seed, output_dir))
        successes = int(checkpoint.parent.name) // 250 - 1  # 0, 1, 2 successes at steps 250, 500, 750
        return ConditionResult(robot, policy, task, ["success"] * successes + ["fail"] * (trials - successes))

    monkeypatch.setattr(learning_curve, "evaluate", fake_evaluate)
    final = [ConditionResult("airec", "hierarchical_sarnn", task, ["success"] * 8 + ["fall"] * 2) for task in ("blue", "white")]
    final.append(ConditionResult("airec", "single_sarnn", "blue", ["fail"] * 10))  # another policy's row: not used
    points = evaluate_curve("hierarchical_sarnn", "airec", run, ("blue", "white"), 10, 1000, tmp_path / "curve", final,
                            policy_overrides={"measured_input_weight": 0.8})

    assert [p.step for p in points] == [250, 500, 750, 1000]  # by step, not by folder order
    assert [(name, task) for name, task, *_ in calls] == [(f"{s:06d}", t) for s in (250, 500, 750) for t in ("blue", "white")]
    assert all(trials == 10 and seed == 1000 for *_, trials, seed, _ in calls)  # the table's trials and seed
    assert calls[0][-1] == tmp_path / "curve" / "hierarchical_sarnn" / "000250" / "blue"
    assert [(p.successes, p.trials) for p in points] == [(0, 20), (2, 20), (4, 20), (16, 20)]
    assert points[-1].counts["white"] == {"success": 8, "fall": 2, "fail": 0}

    json_path, png_path = write_learning_curve("airec", points, tmp_path)
    assert [p["successes"] for p in json.loads(json_path.read_text())["points"]] == [0, 2, 4, 16]
    assert png_path.stat().st_size > 0


def test_the_table_is_reused_for_the_save_it_was_made_from_and_no_table_means_every_save_is_evaluated(
        tmp_path, monkeypatch):
    run = _run(tmp_path, (2, 4), last=4)
    evaluated = []

    def fake_evaluate(checkpoint, robot, policy, task, trials, seed, output_dir, quiet=False, policy_overrides=None):
        evaluated.append(checkpoint.parent.name)
        return ConditionResult(robot, policy, task, ["fail"] * trials)

    monkeypatch.setattr(learning_curve, "evaluate", fake_evaluate)
    table = [ConditionResult("airec", "hierarchical_sarnn", "blue", ["success"] * 3)]
    # A table made from the step-2 save (a picked one): that save reuses it, the last one is evaluated.
    points = evaluate_curve("hierarchical_sarnn", "airec", run, ("blue",), 3, 1000, tmp_path / "curve", table,
                            final_checkpoint=run / "checkpoints" / "000002" / "pretrained_model")
    assert evaluated == ["000004"] and [p.successes for p in points] == [3, 0]
    evaluated.clear()
    points = evaluate_curve("hierarchical_sarnn", "airec", run, ("blue",), 3, 1000, tmp_path / "validation", [])
    assert evaluated == ["000002", "000004"] and [p.trials for p in points] == [3, 3]


def test_the_picked_save_does_best_on_its_worst_condition_then_overall_then_is_the_later_one():
    def point(step, *successes):
        counts = {task: {"success": k, "fall": 0, "fail": 10 - k} for task, k in zip(("blue", "white"), successes)}
        return CurvePoint("hierarchical_sarnn", step, counts, sum(successes), 10 * len(successes))

    # Seed 1000's stay-after-release run on its validation trials (two of its conditions): a tie in all,
    # but the last save never lifts one box.
    assert pick_save([point(1500, 7, 2), point(2000, 0, 9)]).step == 1500
    assert pick_save([point(1000, 3, 8), point(1500, 3, 9), point(2000, 10, 2)]).step == 1500  # then overall
    assert pick_save([point(500, 4, 6), point(1000, 6, 4), point(1500, 0, 0)]).step == 1000  # then the later
    with pytest.raises(ValueError, match="no saved checkpoint"):
        pick_save([])


def test_chart_draws_the_better_policy_higher():
    points = [CurvePoint("hierarchical_sarnn", s, {}, k, 40) for s, k in ((250, 0), (500, 10), (1000, 30))]
    points += [CurvePoint("single_sarnn", s, {}, 0, 40) for s in (250, 500, 1000)]
    image = curve_chart("airec", points)

    def top_row(colour):
        plot = image[:, 60:image.shape[1] - 180]  # left of the legend's swatches
        rows = np.nonzero(np.all(plot == np.array(colour, np.uint8), axis=-1).any(axis=1))[0]
        return rows.min(), rows.max()

    hier_top, _ = top_row(PALETTE[0])
    single_top, single_bottom = top_row(PALETTE[1])
    assert hier_top < single_top - 100  # 75% success drawn well above 0%
    assert single_bottom - single_top < 12  # 0% throughout: a flat line (with its dots)

"""Outcome tables of the reproduction (Table I / Table II layout, Wilson intervals)."""

import json

import pytest

from lerobot_hdpl.experiments.tables import ConditionResult, markdown_table, wilson_interval, write_tables


def test_wilson_interval_matches_reference_values():
    # Reference values of the Wilson score interval (z = 1.96).
    low, high = wilson_interval(5, 10)
    assert low == pytest.approx(0.2366, abs=1e-3) and high == pytest.approx(0.7634, abs=1e-3)
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-3)
    low, high = wilson_interval(50, 50)
    assert high == pytest.approx(1.0) and low == pytest.approx(0.9287, abs=1e-3)


def test_counts_follow_the_paper_columns_and_reject_unknown_outcomes():
    result = ConditionResult("tomm", "hierarchical_sarnn", "box_22cm",
                             outcomes=["success", "fail", "force_error", "success"], both_reached=[True, False, True, True])
    assert result.counts() == {"success": 2, "force_error": 1, "fail": 1}
    bad = ConditionResult("tomm", "single_sarnn", "box_22cm", outcomes=["fall"])
    with pytest.raises(ValueError, match="unknown outcome.*fall"):
        bad.counts()


def test_markdown_and_json_put_the_paper_beside_ours(tmp_path):
    results = [ConditionResult("airec", "single_sarnn", "white", outcomes=["fail"] * 9 + ["success"],
                               both_reached=[True] * 4 + [False] * 6, lifted=[True] * 3 + [False] * 7)]
    table = markdown_table(results)
    # success / fall / fail, both reached, lifted (the fails that lifted the box are told apart)
    assert "| single_sarnn | white | 1/10 | 0/10 | 9/10 | 4/10 | 3/10 |" in table
    assert "0/10 / 0/10 / 10/10" in table  # Table II: single LSTM, white box
    md_path, json_path = write_tables(results, tmp_path, "table2")
    row = json.loads(json_path.read_text())[0]
    assert row["counts"] == {"success": 1, "fall": 0, "fail": 9}
    assert (row["both_reached"], row["lifted"]) == (4, 3)
    assert row["paper_counts"] == {"success": 0, "fall": 0, "fail": 10}
    assert md_path.read_text() == table


def test_success_is_also_counted_per_table_position():
    """Right of centre / centre / left of centre, from each trial's `condition.position_index`."""
    result = ConditionResult("tomm", "hierarchical_sarnn", "box_22cm",
                             outcomes=["success", "success", "fail", "success", "fail"],
                             positions=[1, 2, 0, 1, 0])
    assert result.success_by_position() == {"right of centre": [0, 2], "centre": [2, 2], "left of centre": [1, 1]}
    assert "| 0.23-0.88 | 0/2 / 2/2 / 1/1 |" in markdown_table([result])
    assert "success by position (right of centre / centre / left of centre)" in markdown_table([result])
    # an outcome log written before the env logged conditions: no breakdown, said as such
    old = ConditionResult("tomm", "hierarchical_sarnn", "box_22cm", outcomes=["fail"])
    assert old.success_by_position() is None and old.to_json()["success_by_position"] is None
    assert "| 0.00-0.79 | n/a |" in markdown_table([old])
    for positions, match in (([1], "1 positions for 2 trials"), ([1, 3], "unknown table position index 3")):
        with pytest.raises(ValueError, match=match):
            ConditionResult("tomm", "single_sarnn", "box_22cm", outcomes=["fail", "fail"], positions=positions).to_json()


@pytest.mark.parametrize("robot", ["tomm", "airec"])
def test_position_indices_mean_the_same_place_on_both_robots(robot):
    """`TABLE_POSITIONS` names index 0 right of centre (-y), 1 centre, 2 left of centre, for every object."""
    from lerobot_hdpl.envs import conditions

    for condition in conditions(robot, "taught") + conditions(robot, "untrained" if robot == "airec" else "box_22cm"):
        y = condition.position[1]
        assert (y < 0, y == 0, y > 0)[condition.position_index], condition

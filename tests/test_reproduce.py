"""`lerobot-hdpl reproduce --quick`: the whole experiment pipeline at toy scale (a smoke test;
its numbers are not results), through the installed console scripts."""

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lerobot_hdpl.experiments.pipeline import prune_superseded_checkpoints, read_outcomes
from lerobot_hdpl.figures import COMPARISON_FIGURE, FIGURE_FILES, REACH_STEPS

CLI = str(Path(sys.executable).parent / "lerobot-hdpl")


@pytest.mark.slow
def test_quick_reproduction_writes_table1_and_resumes(tmp_path):
    out = tmp_path / "repro"
    cmd = [CLI, "reproduce", "--robot", "tomm", "--quick", "--out", str(out), "--quiet"]
    subprocess.run(cmd, check=True, timeout=900)

    rows = json.loads((out / "tomm" / "table1_tomm.json").read_text())
    assert [(r["policy"], r["task"]) for r in rows] == [("hierarchical_sarnn", "box_22cm"), ("single_sarnn", "box_22cm")]
    for row in rows:
        assert sum(row["counts"].values()) == row["trials"] == 2
        assert set(row["counts"]) == {"success", "force_error", "fail"}
        assert row["paper_counts"] is not None and 0 <= row["both_reached"] <= 2
    table = (out / "tomm" / "table1_tomm.md").read_text()
    assert "| hierarchical_sarnn | box_22cm |" in table and "5/10 / 3/10 / 2/10" in table
    run = json.loads((out / "tomm" / "run.json").read_text())
    assert run["budget"]["name"] == "quick" and "train_single_sarnn_s" in run["timings_s"]
    first_timings = run["timings_s"]
    # The counts are lerobot-eval's: its eval_info.json agrees with the env's outcome log.
    eval_dir = out / "tomm" / "eval" / "hierarchical_sarnn" / "box_22cm"
    info = json.loads((eval_dir / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 2

    # A second run redoes nothing: no training or evaluation log is rewritten.
    logs = sorted((out / "tomm").rglob("*.log"))
    stamps = {p: p.stat().st_mtime_ns for p in logs if "collect" not in p.name}
    second = subprocess.run(cmd, check=True, timeout=900, capture_output=True, text=True)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    assert "reusing the 4 demonstrations" in second.stdout
    # ... and keeps the times of the first run rather than the ~0 s of the skip.
    rerun = json.loads((out / "tomm" / "run.json").read_text())["timings_s"]
    assert rerun["train_single_sarnn_s"] == run["timings_s"]["train_single_sarnn_s"]
    assert rerun["collect_s"] == run["timings_s"]["collect_s"]

    # The figures come from the same checkpoints, run in closed loop with their traces.
    hier = out / "tomm" / "train" / "hierarchical_sarnn" / "checkpoints" / "last" / "pretrained_model"
    figs = out / "tomm" / "figures"
    import cv2

    shapes = {name: cv2.imread(str(figs / name)).shape for name in FIGURE_FILES}
    assert shapes["fig7_pca_states.png"][1] >= 3 * 360  # Left, Right and Union panels
    assert shapes["lift_heights.png"][1] >= 2 * 620  # the policy beside the demonstrator
    assert 300 <= shapes["face_gaps.png"][0] < 2 * 300  # one row: the one quick-mode untaught episode
    assert shapes["face_gaps.png"][1] >= 2 * 620  # ... the policy beside the demonstrator
    assert shapes["fig8_hier_vs_single.png"][1] >= 2 * 360  # hierarchical beside single
    assert shapes["sideways_drift.png"][0] >= 2 * 300  # every episode's drift above the push test
    assert shapes["points_vs_box.png"][1] >= 2 * 5 * 64  # both sides' images, 5x
    probe = json.loads((figs / "points_vs_box.json").read_text())
    assert probe["resets"] == 3 * 12 and probe["tasks"] == ["box_22cm", "box_26cm", "box_32cm"]
    assert probe["box_y_spread_m"] > 0.03  # the three table positions, 5 cm apart
    reach = json.loads((figs / "reach_vs_box.json").read_text())
    assert reach["resets"] == 3 * 12 and reach["steps"] == REACH_STEPS
    assert shapes["reach_vs_box.png"][1] >= 3 * 560  # sideways, closing and state-readout panels
    # By the probe's last step TOMM's demonstrator has closed on every box: each hand follows where
    # it stands and the gap fits its width. The toy policy's states are all read (hierarchical).
    demonstrator_end = reach["last_step"]["demonstrator"]
    assert all(abs(demonstrator_end["sideways_gain"][side] - 1) < 0.1 for side in ("left", "right"))
    assert abs(demonstrator_end["width_gain"] - 1) < 0.1
    assert set(reach["policy"]["state_box_y_readout_rms_m"]) == {"left_h", "right_h", "union_h"}
    grasps = json.loads((figs / "grasps.json").read_text())
    policy_episodes, demonstrator_episodes = grasps["policy"]["episodes"], grasps["demonstrator"]["episodes"]
    assert [(e["task"], e["seed"]) for e in policy_episodes] == [(e["task"], e["seed"]) for e in demonstrator_episodes]
    assert len(policy_episodes) == 3  # one quick-mode episode per shown condition
    assert grasps["demonstrator"]["by_outcome"]["success"]["episodes"] == 3  # TOMM's demonstrator lifts every box
    grasps_md = (figs / "grasps.md").read_text()
    assert "| demonstrator | success | 3 |" in grasps_md
    # ... and per box width, where the demonstrator presses past each box's faces.
    assert [line for line in grasps_md.splitlines() if line.startswith("## ")] == [
        "## All conditions", "## box_26cm", "## box_32cm", "## box_22cm"]
    for task, entry in grasps["demonstrator"]["by_task"].items():
        assert entry["success"]["episodes"] == 1, task
        assert max(entry["success"]["closest_face_gap_cm"]) < 0.0, (task, entry)

    from lerobot_hdpl.figures import load_policy, rollout

    # Both policies trained with the budget's shared recipe.
    for policy in ("hierarchical_sarnn", "single_sarnn"):
        pretrained = out / "tomm" / "train" / policy / "checkpoints" / "last" / "pretrained_model"
        train_cfg = json.loads((pretrained / "train_config.json").read_text())
        assert (train_cfg["batch_size"], train_cfg["policy"]["optimizer_lr"]) == (2, 3e-3)
        assert train_cfg["policy"]["image_loss_pair_fraction"] == 0.25

    run = rollout(*load_policy(hier), "tomm", "box_22cm", seed=7)
    steps = len(run.left_images)
    assert run.measured_state.shape == run.predicted_state.shape == (steps, 10)
    assert run.trace["union_c"].shape == (steps, 20) and run.trace["left_points"].shape == (steps, 5, 2)
    assert run.heights.shape == (steps, 3)  # left hand, right hand, box: for lift_heights.png
    assert run.box_offsets.shape == (steps, 2) and np.all(np.abs(run.box_offsets[0]) < 1e-6)  # from where it stood
    assert np.all((run.trace["left_points"] >= 0) & (run.trace["left_points"] <= 1))

    # The open-loop check runs the same checkpoint on the recorded episodes it was trained on.
    dataset = out / "tomm" / "dataset"
    open_loop = tmp_path / "open_loop"
    subprocess.run([CLI, "open-loop", "--policy", str(hier), "--dataset", str(dataset), "--episodes", "0", "2",
                    "--out", str(open_loop)], check=True, timeout=900)
    result = json.loads((open_loop / "open_loop.json").read_text())
    assert sorted(result["episodes"]) == ["0", "2"]
    # The quick set's first episodes all stand the box right of centre: no positions to compare.
    assert result["box_y_m"] == [-0.05, -0.05] and result["box_following"] is None
    for side in ("left", "right"):
        mean = result["mean"][side]
        assert len(mean["point_steps"]) == 5 and all(0 <= s <= 2 ** 0.5 for s in mean["point_steps"])
        assert mean["command_error"] > 0 and mean["touch_error"] is not None  # TOMM: force and proximity
    assert cv2.imread(str(open_loop / "open_loop_episode_2.png")).shape[0] >= 3 * 360
    wrong = subprocess.run([CLI, "open-loop", "--policy", str(hier), "--dataset", str(dataset), "--episodes", "99",
                            "--out", str(open_loop)], capture_output=True, text=True, timeout=900)
    assert wrong.returncode != 0 and "--episodes [99] not in" in wrong.stderr

    # LeRobot's ACT and Diffusion Policy join the same folder: the SARNN runs are reused, the
    # baselines train on the same dataset with their own flags, and all four are compared.
    subprocess.run([*cmd, "--policies", "hierarchical_sarnn", "single_sarnn", "act", "diffusion"], check=True, timeout=900)
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps
    for baseline, key, value in (("act", "chunk_size", 20), ("diffusion", "num_inference_steps", 10)):
        train_cfg = json.loads((out / "tomm" / "train" / baseline / "checkpoints" / "last" / "pretrained_model"
                                / "train_config.json").read_text())
        assert (train_cfg["steps"], train_cfg["batch_size"], train_cfg["policy"][key]) == (4, 8, value)
        assert train_cfg["policy"]["pretrained_backbone_weights"] is None  # nothing downloaded
        # A finished run keeps only the checkpoint it is evaluated from (each save is hundreds of MB).
        saved = sorted(c.name for c in (out / "tomm" / "train" / baseline / "checkpoints").iterdir())
        assert saved == ["000004", "last"]
    sarnn_saves = sorted(c.name for c in (out / "tomm" / "train" / "single_sarnn" / "checkpoints").iterdir())
    assert sarnn_saves == ["000001", "000002", "000003", "000004", "last"]  # small: all kept
    assert json.loads((out / "tomm" / "train" / "act" / "checkpoints" / "last" / "pretrained_model"
                       / "config.json").read_text())["dim_model"] == 64  # the smoke test's toy size
    act = out / "tomm" / "train" / "act" / "checkpoints" / "last" / "pretrained_model"
    wrong = subprocess.run([CLI, "open-loop", "--policy", str(act), "--dataset", str(dataset), "--out", str(open_loop)],
                           capture_output=True, text=True, timeout=900)
    assert wrong.returncode != 0 and "is a act checkpoint; open-loop reads SARNN traces" in wrong.stderr
    comparison = json.loads((out / "tomm" / "comparison_tomm.json").read_text())["rows"]
    assert [r["policy"] for r in comparison] == ["hierarchical_sarnn", "single_sarnn", "act", "diffusion"]
    table1 = {r["policy"]: r["counts"] for r in json.loads((out / "tomm" / "table1_tomm.json").read_text())}
    for row in comparison:
        counts = table1[row["policy"]]
        assert {name: row["conditions"]["box_22cm"][name] for name in counts} == counts  # lerobot-eval's counts
        assert row["parameters"] > 0 and 0 < row["latency_p50_ms"] <= row["latency_p99_ms"] and row["steps_timed"] > 0
        assert row["train_s"] > 0
    params = {r["policy"]: r["parameters"] for r in comparison}
    assert params["hierarchical_sarnn"] < params["act"] and params["single_sarnn"] < params["diffusion"]

    # A folder whose figures lack one that a newer version writes gets them redrawn, and nothing else.
    (figs / "grasps.md").unlink()
    subprocess.run(cmd, check=True, timeout=900)
    assert (figs / "grasps.md").exists()
    assert {p: p.stat().st_mtime_ns for p in stamps if p.name != "figures.log"} == {
        p: t for p, t in stamps.items() if p.name != "figures.log"}
    run = json.loads((out / "tomm" / "run.json").read_text())
    assert run["policies"] == ["hierarchical_sarnn", "single_sarnn", "act", "diffusion"]
    assert run["timings_s"]["train_single_sarnn_s"] == first_timings["train_single_sarnn_s"]

    # More steps continue the finished SARNN runs: what came from the 4-step saves is redone from
    # the 6-step ones, the baselines' results are kept, and the training time accumulates.
    act_eval = out / "tomm" / "eval" / "act" / "box_22cm" / "eval.log"
    act_stamp = act_eval.stat().st_mtime_ns
    subprocess.run([*cmd, "--steps", "6"], check=True, timeout=600)
    for policy in ("hierarchical_sarnn", "single_sarnn"):
        last = (out / "tomm" / "train" / policy / "checkpoints" / "last").resolve()
        assert last.name == "000006"
        marker = json.loads((out / "tomm" / "eval" / policy / "box_22cm" / "hdpl_done.json").read_text())
        assert marker["checkpoint_id"] == str(last / "pretrained_model")
        assert json.loads((out / "tomm" / "eval" / policy / "profile.json").read_text())["checkpoint_id"] == marker["checkpoint_id"]
    drawn_from = json.loads((out / "tomm" / "figures" / "checkpoints.json").read_text())
    assert all("000006" in path for path in drawn_from.values())
    assert act_eval.stat().st_mtime_ns == act_stamp
    continued = json.loads((out / "tomm" / "run.json").read_text())["timings_s"]
    assert continued["train_single_sarnn_s"] > first_timings["train_single_sarnn_s"]

    # The hierarchical policy alone gets its figures too. Continued past the single one's save, it
    # redraws them without Fig. 8, and removes the Fig. 8 that showed its earlier save.
    alone = subprocess.run([*cmd, "--steps", "8", "--policies", "hierarchical_sarnn"], check=True, timeout=600,
                           capture_output=True, text=True)
    assert "removed" in alone.stdout and not (figs / COMPARISON_FIGURE).exists()
    drawn_from = json.loads((figs / "checkpoints.json").read_text())
    assert list(drawn_from) == ["hierarchical_sarnn"] and "000008" in drawn_from["hierarchical_sarnn"]
    assert all((figs / name).stat().st_mtime_ns > act_stamp for name in FIGURE_FILES if name != COMPARISON_FIGURE)


def test_outcomes_keep_the_first_episode_of_each_seed_and_check_lerobot_eval(tmp_path):
    records = [
        {"seed": 1000, "outcome": "success", "both_reached": True, "lifted": True, "condition": {"position_index": 1}},
        {"seed": None, "outcome": "fail"},  # a vector env's auto-reset episode: not a trial
        {"seed": 1001, "outcome": "force_error", "both_reached": True, "lifted": False,
         "condition": {"position_index": 2}},
        {"seed": 1001, "outcome": "fail"},  # the same seed again: only its first episode counts
    ]
    (tmp_path / "outcomes.jsonl").write_text("\n".join(json.dumps(r) for r in records) + "\n")
    (tmp_path / "eval_info.json").write_text(json.dumps({"overall": {"pc_success": 50.0, "n_episodes": 2}}))
    result = read_outcomes(tmp_path, "tomm", "hierarchical_sarnn", "box_22cm", trials=2)
    assert result.counts() == {"success": 1, "force_error": 1, "fail": 0}
    assert result.both_reached == [True, True] and result.lifted == [True, False]
    assert result.positions == [1, 2]

    (tmp_path / "eval_info.json").write_text(json.dumps({"overall": {"pc_success": 0.0, "n_episodes": 2}}))
    with pytest.raises(RuntimeError, match="outcome log has 1 successes but lerobot-eval counted 0"):
        read_outcomes(tmp_path, "tomm", "hierarchical_sarnn", "box_22cm", trials=2)
    with pytest.raises(RuntimeError, match="logged 2 finished episodes, expected 3"):
        read_outcomes(tmp_path, "tomm", "hierarchical_sarnn", "box_22cm", trials=3)


def test_a_finished_run_keeps_only_the_checkpoint_last_points_to(tmp_path):
    checkpoints = tmp_path / "checkpoints"
    for step in ("000002", "000004", "000006"):
        (checkpoints / step / "pretrained_model").mkdir(parents=True)
    (checkpoints / "last").symlink_to("000004")  # e.g. a resumed run whose last save was step 4
    deleted = prune_superseded_checkpoints(tmp_path)
    assert sorted(p.name for p in deleted) == ["000002", "000006"]
    assert sorted(p.name for p in checkpoints.iterdir()) == ["000004", "last"]
    assert (checkpoints / "last" / "pretrained_model").is_dir()


def test_a_finished_run_asked_for_more_steps_resumes_into_its_own_folder(tmp_path, monkeypatch):
    import lerobot_hdpl.experiments.pipeline as pipeline

    run = tmp_path / "moved" / "hierarchical_sarnn"  # e.g. a run copied from another folder
    (run / "checkpoints" / "000004" / "pretrained_model").mkdir(parents=True)
    (run / "checkpoints" / "last").symlink_to("000004")
    (run / pipeline.DONE_MARKER).write_text(json.dumps({"steps": 4}))
    commands = []
    monkeypatch.setattr(pipeline, "run_logged", lambda cmd, log, **kw: commands.append(cmd))

    pipeline.train("hierarchical_sarnn", "hdpl/tomm", tmp_path / "data", run, steps=4, batch_size=2, seed=0)
    assert commands == []  # finished with the steps asked for: not redone
    pipeline.train("hierarchical_sarnn", "hdpl/tomm", tmp_path / "data", run, steps=6, batch_size=2, seed=0)
    (cmd,) = commands
    assert "--resume=true" in cmd and "--steps=6" in cmd
    assert f"--output_dir={run}" in cmd and f"--dataset.root={tmp_path / 'data'}" in cmd
    assert json.loads((run / pipeline.DONE_MARKER).read_text())["steps"] == 6
    assert pipeline.training_finished(run, 6) and not pipeline.training_finished(run, 8)


def test_an_evaluation_of_an_earlier_save_is_stale(tmp_path):
    from lerobot_hdpl.experiments.pipeline import DONE_MARKER, checkpoint_id, evaluation_finished

    checkpoints = tmp_path / "train" / "checkpoints"
    for step in ("000004", "000006"):
        (checkpoints / step / "pretrained_model").mkdir(parents=True)
    (checkpoints / "last").symlink_to("000004")
    pretrained = checkpoints / "last" / "pretrained_model"
    evaluation = tmp_path / "eval"
    evaluation.mkdir()
    assert not evaluation_finished(evaluation, pretrained)
    (evaluation / DONE_MARKER).write_text(json.dumps({"checkpoint_id": checkpoint_id(pretrained)}))
    assert evaluation_finished(evaluation, pretrained)
    (checkpoints / "last").unlink()
    (checkpoints / "last").symlink_to("000006")  # training continued
    assert not evaluation_finished(evaluation, pretrained)
    # A marker from before ids were recorded is judged by its age against the save's.
    (evaluation / DONE_MARKER).write_text(json.dumps({"checkpoint": str(pretrained)}))
    assert evaluation_finished(evaluation, pretrained)
    saved_at = (checkpoints / "000006" / "pretrained_model").stat().st_mtime
    os.utime(evaluation / DONE_MARKER, (saved_at - 60, saved_at - 60))  # evaluated before the save
    assert not evaluation_finished(evaluation, pretrained)


def test_a_copied_output_folder_keeps_its_evaluations_and_figures(tmp_path):
    # `cp -r outputs/reproduce outputs/reproduce_trials50` is how the README gets 50 trials per condition.
    from lerobot_hdpl.experiments.pipeline import DONE_MARKER, checkpoint_id, evaluation_finished, made_from

    original = tmp_path / "reproduce" / "airec"
    checkpoints = original / "train" / "hierarchical_sarnn" / "checkpoints"
    for step in ("000004", "000006"):
        (checkpoints / step / "pretrained_model").mkdir(parents=True)
    (checkpoints / "last").symlink_to("000006")
    evaluation = original / "eval" / "hierarchical_sarnn" / "cardboard"
    evaluation.mkdir(parents=True)
    last = checkpoints / "last" / "pretrained_model"
    (evaluation / DONE_MARKER).write_text(json.dumps({"checkpoint_id": checkpoint_id(last)}))
    shutil.copytree(tmp_path / "reproduce", tmp_path / "copy", symlinks=True)
    copy = tmp_path / "copy" / "airec"
    copied_last = copy / "train" / "hierarchical_sarnn" / "checkpoints" / "last" / "pretrained_model"
    assert checkpoint_id(copied_last) != checkpoint_id(last)  # another absolute path ...
    assert evaluation_finished(copy / "eval" / "hierarchical_sarnn" / "cardboard", copied_last)  # ... the same save
    assert made_from(copy / "figures.json", checkpoint_id(last), copied_last)
    earlier = checkpoint_id(checkpoints / "000004" / "pretrained_model")
    assert not made_from(copy / "figures.json", earlier, copied_last)
    single = checkpoint_id(last).replace("hierarchical_sarnn", "single_sarnn")
    assert not made_from(copy / "figures.json", single, copied_last)  # another policy's save of that step


def _trials_asked(cmd: list[str]) -> int:
    return int(next(c for c in cmd if c.startswith("--eval.n_episodes=")).split("=")[1])


def _evaluations_with_a_fake_lerobot_eval(tmp_path, monkeypatch):
    """(pipeline, a save, its evaluation folder, the lerobot-eval commands run): pipeline.run_logged
    stands in for lerobot-eval, records the command and writes what the env and lerobot-eval would
    (seed 0 a success, the others fails)."""
    from lerobot_hdpl.experiments import pipeline

    pretrained = tmp_path / "train" / "checkpoints" / "000004" / "pretrained_model"
    pretrained.mkdir(parents=True)
    evaluation = tmp_path / "eval"
    commands = []

    def fake_eval(cmd, log, **kw):
        commands.append(cmd)
        n = _trials_asked(cmd)
        with open(evaluation / "outcomes.jsonl", "a") as f:
            for seed in range(n):
                f.write(json.dumps({"seed": seed, "outcome": "success" if seed == 0 else "fail"}) + "\n")
        (evaluation / "eval_info.json").write_text(json.dumps({"overall": {"n_episodes": n, "pc_success": 100.0 / n}}))

    monkeypatch.setattr(pipeline, "run_logged", fake_eval)
    return pipeline, pretrained, evaluation, commands


def test_evaluation_with_other_policy_overrides_is_redone_and_passes_them_to_lerobot_eval(tmp_path, monkeypatch):
    pipeline, pretrained, evaluation, commands = _evaluations_with_a_fake_lerobot_eval(tmp_path, monkeypatch)
    args = (pretrained, "airec", "hierarchical_sarnn", "blue", 2, 0, evaluation)
    pipeline.evaluate(*args)
    pipeline.evaluate(*args)  # finished: read back
    assert len(commands) == 1 and not any("measured_input_weight" in c for c in commands[0])
    pipeline.evaluate(*args, policy_overrides={"measured_input_weight": 0.8})
    assert len(commands) == 2 and "--policy.measured_input_weight=0.8" in commands[1]
    pipeline.evaluate(*args, policy_overrides={"measured_input_weight": 0.8})
    assert len(commands) == 2


def test_an_evaluation_with_another_trial_count_is_redone(tmp_path, monkeypatch):
    # `reproduce --trials 50` on a folder evaluated with the default 10 must not read the old log back
    # (it used to: read_outcomes then failed on 10 logged trials, expected 50).
    pipeline, pretrained, evaluation, commands = _evaluations_with_a_fake_lerobot_eval(tmp_path, monkeypatch)
    args = (pretrained, "airec", "hierarchical_sarnn", "blue")
    assert pipeline.evaluate(*args, 2, 0, evaluation).trials == 2
    assert pipeline.evaluate(*args, 5, 0, evaluation).trials == 5
    assert pipeline.evaluate(*args, 5, 0, evaluation).trials == 5  # finished: read back
    assert [_trials_asked(c) for c in commands] == [2, 5]
    assert pipeline.evaluation_finished(evaluation, pretrained, trials=5)
    assert not pipeline.evaluation_finished(evaluation, pretrained, trials=2)
    # A marker from before trial counts were recorded: its outcome log says how many ran.
    marker = evaluation / pipeline.DONE_MARKER
    marker.write_text(json.dumps({k: v for k, v in json.loads(marker.read_text()).items() if k != "trials"}))
    assert pipeline.evaluation_finished(evaluation, pretrained, trials=5)
    assert not pipeline.evaluation_finished(evaluation, pretrained, trials=10)


def test_training_input_noise_and_temperature_reach_lerobot_train_from_the_command_line(monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce

    budgets = []
    monkeypatch.setattr(reproduce, "reproduce", lambda robot, budget, out, **kw: budgets.append(budget))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    reproduce.run(parser.parse_args(["--robot", "airec"]))
    reproduce.run(parser.parse_args(["--robot", "airec", "--input-noise-std", "0", "--temperature", "0.01"]))
    assert [b.input_noise_std for b in budgets] == [None, 0.0]
    assert [b.temperature for b in budgets] == [None, 0.01]
    # No override: the policies' own defaults, written out so the training log shows them.
    default_flags = reproduce.train_arguments("airec", budgets[0])
    assert "--policy.input_noise_std=0.1" in default_flags and "--policy.temperature=0.0001" in default_flags
    asked_flags = reproduce.train_arguments("airec", budgets[1])
    assert "--policy.input_noise_std=0.0" in asked_flags and "--policy.temperature=0.01" in asked_flags
    assert not any("anneal" in flag or "hold_steps" in flag for flag in default_flags + asked_flags)
    # The states' own noise is passed only when asked (unset, the policies use input_noise_std).
    assert not any("state_noise_std" in flag for flag in default_flags + asked_flags)
    reproduce.run(parser.parse_args(["--robot", "tomm", "--state-noise-std", "0.02"]))
    assert budgets[2].state_noise_std == 0.02 and budgets[2].input_noise_std is None
    assert "--policy.state_noise_std=0.02" in reproduce.train_arguments("tomm", budgets[2])
    assert reproduce.sarnn_recipe("tomm", budgets[2])["policy.state_noise_std"] == 0.02
    # Feeding back the model's own states: written out by default (0, teacher forcing) and when asked.
    assert "--policy.state_feedback_weight=0.0" in default_flags
    reproduce.run(parser.parse_args(["--robot", "tomm", "--state-feedback-weight", "0.5"]))
    assert "--policy.state_feedback_weight=0.5" in reproduce.train_arguments("tomm", budgets[3])
    assert reproduce.sarnn_recipe("tomm", budgets[3])["policy.state_feedback_weight"] == 0.5
    assert not any("state_feedback_motion_weight" in flag for flag in default_flags + reproduce.train_arguments("tomm", budgets[3]))
    # Commands read out as offsets from the measured state: off by default (written out), on when asked.
    assert "--policy.action_offset_from_state=false" in default_flags
    reproduce.run(parser.parse_args(["--robot", "tomm", "--action-offset-from-state"]))
    assert budgets[4].action_offset_from_state is True
    assert "--policy.action_offset_from_state=true" in reproduce.train_arguments("tomm", budgets[4])
    assert reproduce.sarnn_recipe("tomm", budgets[4])["policy.action_offset_from_state"] is True
    assert not any("action_offset_entries" in flag for flag in reproduce.train_arguments("tomm", budgets[4]))
    reproduce.run(parser.parse_args(["--robot", "tomm", "--action-offset-from-state", "--action-offset-entries", "1"]))
    assert "--policy.action_offset_entries=[1]" in reproduce.train_arguments("tomm", budgets[5])
    assert reproduce.sarnn_recipe("tomm", budgets[5])["policy.action_offset_entries"] == [1]
    # Touch fed back, the joints teacher-forced: the motion entries' own share, passed only when asked.
    reproduce.run(parser.parse_args(["--robot", "airec", "--state-feedback-weight", "0.85",
                                     "--state-feedback-motion-weight", "0"]))
    split_flags = reproduce.train_arguments("airec", budgets[6])
    assert "--policy.state_feedback_weight=0.85" in split_flags and "--policy.state_feedback_motion_weight=0.0" in split_flags
    assert reproduce.sarnn_recipe("airec", budgets[6])["policy.state_feedback_motion_weight"] == 0.0
    # Settings the policy config refuses stop the command before it records or trains anything.
    for flags, message in ((["--state-feedback-weight", "1.5"], r"state_feedback_weight must be in \[0, 1\].*1.5"),
                           (["--state-feedback-motion-weight", "-1"], r"state_feedback_motion_weight must be in \[0, 1\]"),
                           (["--state-noise-std", "nan"], r"state_noise_std must be >= 0"),
                           (["--temperature", "0"], r"temperature must be > 0"),
                           (["--action-offset-entries", "1"], r"action_offset_entries=\[1\].*action_offset_from_state is off")):
        with pytest.raises(SystemExit, match=message):
            reproduce.run(parser.parse_args(["--robot", "tomm", *flags]))
    assert len(budgets) == 7


def test_a_temperature_anneal_reaches_lerobot_train_with_its_steps_and_marks_the_recipe(monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce

    budgets = []
    monkeypatch.setattr(reproduce, "reproduce", lambda robot, budget, out, **kw: budgets.append(budget))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    reproduce.run(parser.parse_args(["--robot", "tomm", "--steps", "2000", "--temperature-anneal-from", "0.01"]))
    flags = reproduce.train_arguments("tomm", budgets[0])
    assert "--policy.temperature_anneal_from=0.01" in flags and "--policy.temperature=0.0001" in flags
    hold = round(reproduce.ANNEAL_HOLD_FRACTION * 2000)
    assert f"--policy.temperature_hold_steps={hold}" in flags
    assert f"--policy.temperature_anneal_steps={round(reproduce.ANNEAL_FRACTION * 2000)}" in flags
    # A folder trained without the anneal (its saved config has no such field) is not reused for one with it.
    assert reproduce.sarnn_recipe("tomm", budgets[0])["policy.temperature_anneal_from"] == 0.01


def test_the_filter_weights_reach_the_sarnn_evaluations_only_and_are_noted_in_the_table(tmp_path, monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce
    from lerobot_hdpl.experiments.tables import ConditionResult

    class Evaluated(Exception):
        """Raised where the run goes on to time and draw the policies: not this test's business."""

    evaluations = []

    def fake_evaluate(checkpoint, robot, policy, task, trials, seed, out_dir, policy_overrides=None, **kw):
        evaluations.append((policy, policy_overrides, out_dir))
        return ConditionResult(robot, policy, task, outcomes=["fail"] * trials, both_reached=[False] * trials)

    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: None)  # the dataset's collect
    monkeypatch.setattr(reproduce, "train", lambda policy, *a, **kw: tmp_path / policy / "pretrained_model")
    monkeypatch.setattr(reproduce, "evaluate", fake_evaluate)
    monkeypatch.setattr(reproduce, "cached_profile", lambda *a, **kw: (_ for _ in ()).throw(Evaluated()))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    args = parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--measured-input-weight", "0.8",
                              "--policies", "hierarchical_sarnn", "act"])
    with pytest.raises(Evaluated):
        reproduce.run(args)
    assert {(p, tuple((o or {}).items()), d.relative_to(tmp_path / "airec").parts[:-1]) for p, o, d in evaluations} == {
        ("hierarchical_sarnn", (("measured_input_weight", 0.8),), ("measured_input_weight_0.8", "eval", "hierarchical_sarnn")),
        ("act", (), ("eval", "act"))}  # beside the default evaluations; the baselines' are shared
    table = tmp_path / "airec" / "measured_input_weight_0.8" / "table2_airec.md"
    assert "`--policy.measured_input_weight=0.8`" in table.read_text()
    assert not (tmp_path / "airec" / "table2_airec.md").exists()  # the default table is not overwritten
    with pytest.raises(SystemExit, match=r"--measured-input-weight: .*must be in \[0, 1\].*got 1.5"):
        reproduce.run(parser.parse_args(["--robot", "airec", "--measured-input-weight", "1.5"]))

    # The attention points' and the motion entries' own weights go with it, into a folder named by both.
    for field, weight, bad in (("measured_point_weight", 0.3, -0.1), ("measured_motion_weight", 1.0, 2.0)):
        flag = "--" + field.replace("_", "-")
        evaluations.clear()
        with pytest.raises(Evaluated):
            reproduce.run(parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--policies",
                                             "hierarchical_sarnn", "--measured-input-weight", "0.15", flag, str(weight)]))
        variant = f"measured_input_weight_0.15_{field}_{weight}"
        assert {(tuple(o.items()), d.relative_to(tmp_path / "airec").parts[0]) for _, o, d in evaluations} == {
            ((("measured_input_weight", 0.15), (field, weight)), variant)}
        assert f"`--policy.{field}={weight}`" in (tmp_path / "airec" / variant / "table2_airec.md").read_text()
        with pytest.raises(SystemExit, match=rf"{flag}: {field} must be in \[0, 1\].*got {bad}"):
            reproduce.run(parser.parse_args(["--robot", "airec", flag, str(bad)]))


def test_validation_trials_pick_the_save_the_tables_are_made_from_on_seeds_of_their_own(tmp_path, monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce
    from lerobot_hdpl.experiments import learning_curve
    from lerobot_hdpl.experiments.tables import ConditionResult

    class Evaluated(Exception):
        """Raised where the run goes on to time and draw the policies: not this test's business."""

    def fake_train(policy, repo_id, root, output_dir, **kw):
        for step in (2, 4):  # the quick budget's saves; the earlier one does better on the validation seeds
            (output_dir / "checkpoints" / f"{step:06d}" / "pretrained_model").mkdir(parents=True, exist_ok=True)
        if not (output_dir / "checkpoints" / "last").exists():
            (output_dir / "checkpoints" / "last").symlink_to("000004")
        return output_dir / "checkpoints" / "last" / "pretrained_model"

    evaluations = []

    def fake_evaluate(checkpoint, robot, policy, task, trials, seed, out_dir, policy_overrides=None, **kw):
        step = int(checkpoint.resolve().parent.name)
        evaluations.append((step, trials, seed, out_dir.relative_to(tmp_path / "airec").parts))
        successes = trials if step == 2 else 0
        return ConditionResult(robot, policy, task, ["success"] * successes + ["fail"] * (trials - successes))

    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: None)  # the dataset's collect
    monkeypatch.setattr(reproduce, "train", fake_train)
    monkeypatch.setattr(reproduce, "evaluate", fake_evaluate)
    monkeypatch.setattr(learning_curve, "evaluate", fake_evaluate)
    monkeypatch.setattr(reproduce, "cached_profile", lambda *a, **kw: (_ for _ in ()).throw(Evaluated()))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    with pytest.raises(Evaluated):
        reproduce.run(parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--policies",
                                         "hierarchical_sarnn", "--validation-trials", "3", "--seed", "7"]))
    tasks = reproduce.TEST_TASKS["airec"]
    validation_seed = 7 + reproduce.VALIDATION_SEED_OFFSET
    assert evaluations[:2 * len(tasks)] == [(step, 3, validation_seed, ("validation", "hierarchical_sarnn", f"{step:06d}", t))
                                            for step in (2, 4) for t in tasks]
    # The table: the picked step-2 save, on the table's own trials and seed, into a folder of its own.
    assert evaluations[2 * len(tasks):] == [(2, 2, 7, (reproduce.PICKED_SAVE_DIR, "eval", "hierarchical_sarnn", t))
                                            for t in tasks]
    validation = json.loads((tmp_path / "airec" / "validation" / "validation_airec.json").read_text())
    assert validation["picked"] == {"hierarchical_sarnn": 2}
    assert [p["successes"] for p in validation["points"]] == [3 * len(tasks), 0]
    table = (tmp_path / "airec" / reproduce.PICKED_SAVE_DIR / "table2_airec.md").read_text()
    assert f"seeds from {validation_seed}): hierarchical_sarnn step 2." in table
    assert not (tmp_path / "airec" / "table2_airec.md").exists()  # the last save's table is not overwritten
    with pytest.raises(SystemExit, match=r"--validation-trials must be from 1 to 100000.*got 0"):
        reproduce.run(parser.parse_args(["--robot", "airec", "--validation-trials", "0"]))


def test_a_run_trained_with_other_settings_is_refused_not_reused_or_continued(tmp_path, monkeypatch):
    import lerobot_hdpl.experiments.pipeline as pipeline
    from lerobot_hdpl import reproduce
    from lerobot_hdpl.experiments.budgets import BUDGETS

    run = tmp_path / "hierarchical_sarnn"
    pretrained = run / "checkpoints" / "000004" / "pretrained_model"
    pretrained.mkdir(parents=True)
    (run / "checkpoints" / "last").symlink_to("000004")
    (run / pipeline.DONE_MARKER).write_text(json.dumps({"steps": 4}))
    budget = BUDGETS["quick"]
    recipe = reproduce.sarnn_recipe("airec", budget)
    saved = {"batch_size": 2, "seed": 0,
             "policy": {k.removeprefix("policy."): v for k, v in recipe.items() if k != "batch_size"}}
    saved["policy"]["input_noise_std"] = 0.2  # trained with --input-noise-std 0.2
    (pretrained / "train_config.json").write_text(json.dumps(saved))
    commands = []
    monkeypatch.setattr(pipeline, "run_logged", lambda cmd, log, **kw: commands.append(cmd))

    for steps in (4, 8):  # neither reused (finished) nor continued (more steps)
        with pytest.raises(pipeline.RecipeMismatch, match=r"policy.input_noise_std is 0.2, asked 0.1.*--out"):
            pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=steps,
                           batch_size=2, seed=0, recipe=recipe)
    assert commands == [] and pretrained.exists()  # nothing run, nothing deleted
    saved["policy"]["input_noise_std"] = 0.1
    (pretrained / "train_config.json").write_text(json.dumps(saved))
    pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=4, batch_size=2, seed=0, recipe=recipe)
    assert commands == []  # the same settings: the finished run is reused

    # A run saved before a field existed lacks it, and counts as trained with the field's default.
    saved["policy"]["type"] = "hierarchical_sarnn"
    del saved["policy"]["state_feedback_weight"]
    (pretrained / "train_config.json").write_text(json.dumps(saved))
    pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=4, batch_size=2, seed=0, recipe=recipe)
    assert commands == []
    fed = reproduce.sarnn_recipe("airec", dataclasses.replace(budget, state_feedback_weight=0.5))
    with pytest.raises(pipeline.RecipeMismatch, match=r"policy.state_feedback_weight is 0.0, asked 0.5"):
        pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=4, batch_size=2, seed=0, recipe=fed)


def test_pca_finds_the_direction_of_largest_variance():
    from lerobot_hdpl.experiments.plots import pca_2d

    rng = np.random.default_rng(0)
    samples = rng.normal(size=(500, 3)) * np.array([5.0, 1.0, 0.1]) + 3.0
    mean, components = pca_2d(samples)
    np.testing.assert_allclose(mean, samples.mean(0))
    assert abs(components[0, 0]) > 0.99 and abs(components[1, 1]) > 0.99


def test_parallel_runs_echo_only_progress_lines_with_their_name_and_get_their_threads(tmp_path, capsys):
    from lerobot_hdpl.experiments.pipeline import run_logged

    script = "import os; print('noise'); print('INFO step:5 loss:0.1'); print('threads', os.environ['OMP_NUM_THREADS'])"
    log = tmp_path / "run.log"
    run_logged([sys.executable, "-c", script], log, echo_prefix="single_sarnn", threads=1)
    assert capsys.readouterr().out == "[single_sarnn] step:5 loss:0.1\n"
    assert log.read_text().splitlines()[1:] == ["noise", "INFO step:5 loss:0.1", "threads 1"]  # the log keeps all
    with pytest.raises(RuntimeError, match="exit code 3"):
        run_logged([sys.executable, "-c", "import sys; print('boom'); sys.exit(3)"], log, quiet=True)


def test_demo_trains_the_hierarchical_policy_with_the_demo_budget_and_its_overrides(tmp_path, monkeypatch):
    import argparse

    import lerobot_hdpl.envs.contact_sheet as contact_sheet
    import lerobot_hdpl.reproduce as reproduce_module
    from lerobot_hdpl import demo
    from lerobot_hdpl.experiments.budgets import BUDGETS

    calls = []
    monkeypatch.setattr(contact_sheet, "render_contact_sheets", lambda out: [])
    monkeypatch.setattr(reproduce_module, "reproduce", lambda robot, budget, out, **kw: calls.append((robot, budget, kw)) or [])
    parser = argparse.ArgumentParser()
    demo.add_arguments(parser)
    assert demo.run(parser.parse_args(["--out", str(tmp_path), "--steps", "7"])) == 0
    (robot, budget, kw), = calls
    assert (robot, kw["policies"]) == ("tomm", ["hierarchical_sarnn"])
    assert budget.steps == 7 and budget.trials == BUDGETS["demo"].trials
    assert (budget.learning_rate, budget.batch_size) == (BUDGETS["demo"].learning_rate, BUDGETS["demo"].batch_size)



def test_the_demonstration_flags_reach_the_recording_of_the_demonstrations(tmp_path, monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce

    class Recorded(Exception):
        """Raised once the dataset's collect command is known: training is not this test's business."""

    commands = []

    def fake_run_logged(command, log, **kw):
        commands.append(command)
        raise Recorded()

    monkeypatch.setattr(reproduce, "run_logged", fake_run_logged)
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    for extra in ([], ["--command-noise", "0.03"], ["--ease-grip"], ["--ease-grip", "--eased-grip-depth-mm", "-5"],
                  ["--guarded-close"], ["--placement-jitter-mm", "25"],
                  ["--guarded-close", "--close-hesitation-steps", "10"], ["--demos-per-condition", "8"],
                  ["--squeeze-depth-mm", "8", "24"]):
        with pytest.raises(Recorded):
            reproduce.run(parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), *extra]))
    assert "collect" in commands[0] and "--command-noise" not in commands[0]  # the paper's plain demonstrations
    assert "--ease-grip" not in commands[0] + commands[1]
    assert commands[1][commands[1].index("--command-noise") + 1] == "0.03"
    assert "--ease-grip" in commands[2] and "--command-noise" not in commands[2]
    assert "--eased-grip-depth-mm" not in commands[2] and commands[3][-3:] == ["--ease-grip", "--eased-grip-depth-mm", "-5.0"]
    assert "--guarded-close" not in sum(commands[:4], []) and commands[4][-1] == "--guarded-close"
    assert "--placement-jitter-mm" not in sum(commands[:5], []) and commands[5][-2:] == ["--placement-jitter-mm", "25.0"]
    assert "--close-hesitation-steps" not in sum(commands[:6], [])
    assert commands[6][-3:] == ["--guarded-close", "--close-hesitation-steps", "10.0"]
    assert "--demos-per-condition" not in sum(commands[:7], []) and commands[7][-2:] == ["--demos-per-condition", "8"]
    assert "--squeeze-depth-mm" not in sum(commands[:8], []) and commands[8][-3:] == ["--squeeze-depth-mm", "8.0", "24.0"]
    # outside --quick the episode count follows it: 6 TOMM conditions x 8, not the paper's 24
    with pytest.raises(Recorded):
        reproduce.run(parser.parse_args(["--robot", "tomm", "--out", str(tmp_path), "--demos-per-condition", "8"]))
    assert commands[9][commands[9].index("--episodes") + 1] == "48"
    with pytest.raises(SystemExit, match="--demos-per-condition must be 1..40, got 0"):
        reproduce.run(parser.parse_args(["--robot", "tomm", "--out", str(tmp_path), "--demos-per-condition", "0"]))
    with pytest.raises(SystemExit, match=r"--squeeze-depth-mm \(LOW HIGH in mm\): squeeze_depth_m must satisfy"):
        reproduce.run(parser.parse_args(["--robot", "tomm", "--out", str(tmp_path), "--squeeze-depth-mm", "24", "8"]))
    assert len(commands) == 10  # refused before the recording


def test_every_demonstration_flag_of_reproduce_means_the_same_to_collect():
    """reproduce's recording flags come from collect's table: any value given to reproduce is passed
    on as flags that collect parses back to the same value, and none is passed on where not given."""
    import argparse

    from lerobot_hdpl import reproduce
    from lerobot_hdpl.datasets import collect

    reproduce_parser, collect_parser = argparse.ArgumentParser(), argparse.ArgumentParser()
    reproduce.add_arguments(reproduce_parser)
    collect.add_arguments(collect_parser)
    asked = ["--command-noise", "0.02", "--ease-grip", "--eased-grip-depth-mm", "-5", "--guarded-close",
             "--close-hesitation-steps", "4", "--squeeze-by-force", "--squeeze-overpress-mm", "10",
             "--placement-jitter-mm", "15", "--demos-per-condition", "8", "--squeeze-depth-mm", "30", "40",
             "--stay-after-release"]
    options = collect.demonstration_options(reproduce_parser.parse_args(["--robot", "airec", *asked]))
    assert all(value != collect.DEMONSTRATION_DEFAULTS[name] for name, value in options.items())
    assert set(options) == {flag.removeprefix("--").replace("-", "_") for flag in collect.DEMONSTRATION_FLAGS}
    passed_on = collect.demonstration_flags(options)
    recorded = collect.demonstration_options(collect_parser.parse_args(["--robot", "airec", "--root", "d", *passed_on]))
    assert recorded == options
    plain = collect.demonstration_options(reproduce_parser.parse_args(["--robot", "airec"]))
    assert plain == collect.DEMONSTRATION_DEFAULTS and collect.demonstration_flags(plain) == []


def test_a_run_killed_in_training_keeps_its_collect_time_for_the_resumed_run(tmp_path, monkeypatch):
    import argparse
    import time

    from lerobot_hdpl import reproduce

    class Killed(Exception):
        """The training process dies (a stop, a machine going away)."""

    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: time.sleep(0.2))  # the recording takes its time
    monkeypatch.setattr(reproduce, "train", lambda *a, **kw: (_ for _ in ()).throw(Killed()))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    args = parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--policies", "hierarchical_sarnn"])
    with pytest.raises(Killed):
        reproduce.run(args)
    recorded = json.loads((tmp_path / "airec" / "run.json").read_text())["timings_s"]["collect_s"]
    assert recorded >= 0.2

    # Resumed: the demonstrations are reused in no time, and the time they took to record is kept.
    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: None)
    monkeypatch.setattr(reproduce, "recorded_episodes", lambda root: 10**6)
    with pytest.raises(Killed):
        reproduce.run(args)
    assert json.loads((tmp_path / "airec" / "run.json").read_text())["timings_s"]["collect_s"] == recorded


def test_run_json_records_the_threads_each_training_ran_on(tmp_path, monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce

    class Trained(Exception):
        """Raised at the first evaluation: the trainings are recorded by then."""

    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: None)  # the dataset's collect
    monkeypatch.setattr(reproduce, "train", lambda policy, *a, **kw: tmp_path / policy / "pretrained_model")
    monkeypatch.setattr(reproduce, "evaluate", lambda *a, **kw: (_ for _ in ()).throw(Trained()))
    monkeypatch.setattr(reproduce.os, "cpu_count", lambda: 2)
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    record = tmp_path / "airec" / "run.json"
    for jobs, omp, expected in (("2", None, {"hierarchical_sarnn": 1, "single_sarnn": 1}),  # one core each
                                ("1", None, {"hierarchical_sarnn": None, "single_sarnn": None}),  # torch's default
                                ("1", "1", {"hierarchical_sarnn": 1, "single_sarnn": 1})):  # the caller's
        if omp is None:
            monkeypatch.delenv("OMP_NUM_THREADS", raising=False)
        else:
            monkeypatch.setenv("OMP_NUM_THREADS", omp)
        record.unlink(missing_ok=True)
        with pytest.raises(Trained):
            reproduce.run(parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--jobs", jobs]))
        assert json.loads(record.read_text())["train_threads"] == expected


def test_a_training_seed_of_its_own_trains_from_it_on_the_data_of_the_run_seed(tmp_path, monkeypatch):
    import argparse

    import lerobot_hdpl.experiments.pipeline as pipeline
    from lerobot_hdpl import reproduce

    class Trained(Exception):
        """Raised once the training's seed is known: evaluating is not this test's business."""

    collects, trainings = [], []
    monkeypatch.setattr(reproduce, "run_logged", lambda command, log, **kw: collects.append(command))

    def fake_train(policy, repo_id, root, output_dir, **kw):
        trainings.append(kw["seed"])
        raise Trained()

    monkeypatch.setattr(reproduce, "train", fake_train)
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    for extra in ([], ["--train-seed", "7"]):
        with pytest.raises(Trained):
            reproduce.run(parser.parse_args(["--robot", "airec", "--quick", "--out", str(tmp_path), "--seed", "1001",
                                             "--policies", "hierarchical_sarnn", *extra]))
    assert [c[c.index("--seed") + 1] for c in collects] == ["1001", "1001"]  # the same demonstrations
    assert trainings == [1001, 7]

    # A finished training from another seed is neither reused nor continued.
    run = tmp_path / "run"
    pretrained = run / "checkpoints" / "000004" / "pretrained_model"
    pretrained.mkdir(parents=True)
    (run / "checkpoints" / "last").symlink_to("000004")
    (run / pipeline.DONE_MARKER).write_text(json.dumps({"steps": 4}))
    (pretrained / "train_config.json").write_text(json.dumps({"seed": 1001, "batch_size": 2}))
    monkeypatch.setattr(pipeline, "run_logged", lambda *a, **kw: pytest.fail("trained"))
    with pytest.raises(pipeline.RecipeMismatch, match=r"seed is 1001, asked 7"):
        pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=4, batch_size=2, seed=7,
                       recipe={"batch_size": 2})
    reused = pipeline.train("hierarchical_sarnn", "hdpl/airec", tmp_path / "data", run, steps=4, batch_size=2,
                            seed=1001, recipe={"batch_size": 2})
    assert reused == run / "checkpoints" / "last" / "pretrained_model"


def test_the_figures_of_a_filtered_run_go_beside_its_tables_with_its_weights(tmp_path, monkeypatch):
    from lerobot_hdpl import reproduce
    from lerobot_hdpl.experiments.budgets import BUDGETS

    commands = []

    def fake_run_logged(command, log, quiet=False):
        commands.append((command, log))
        Path(command[command.index("--out") + 1]).mkdir(parents=True)

    monkeypatch.setattr(reproduce, "run_logged", fake_run_logged)
    checkpoints = {p: tmp_path / "train" / p / "pretrained_model" for p in ("hierarchical_sarnn", "single_sarnn")}
    report = tmp_path / "airec" / "measured_input_weight_0.3"
    reproduce.draw_figures(report, "airec", checkpoints, 1000, BUDGETS["quick"], True, {"measured_input_weight": "0.3"})
    (command, log), = commands
    assert command[command.index("--measured-input-weight") + 1] == "0.3"
    assert "--measured-point-weight" not in command  # only what was asked for
    assert Path(command[command.index("--out") + 1]) == report / "figures" and log == report / "figures.log"
    assert json.loads((report / "figures" / "checkpoints.json").read_text()).keys() == checkpoints.keys()


def test_a_filtered_run_records_its_figures_time_beside_the_default_runs(tmp_path, monkeypatch):
    import argparse

    from lerobot_hdpl import reproduce
    from lerobot_hdpl.experiments.tables import ConditionResult

    figure_seconds = iter([180.0, 530.0])
    monkeypatch.setattr(reproduce, "run_logged", lambda *a, **kw: None)  # the dataset's collect
    monkeypatch.setattr(reproduce, "train", lambda policy, *a, **kw: tmp_path / policy / "pretrained_model")
    monkeypatch.setattr(reproduce, "evaluate", lambda checkpoint, robot, policy, task, trials, *a, **kw: ConditionResult(
        robot, policy, task, outcomes=["fail"] * trials, both_reached=[False] * trials))
    monkeypatch.setattr(reproduce, "cached_profile", lambda *a, **kw: None)
    monkeypatch.setattr(reproduce, "comparison_rows", lambda *a, **kw: [])
    comparison = tmp_path / "comparison.md"
    comparison.write_text("")
    monkeypatch.setattr(reproduce, "write_comparison", lambda *a, **kw: (comparison, None, None))
    monkeypatch.setattr(reproduce, "draw_figures", lambda *a, **kw: next(figure_seconds))
    parser = argparse.ArgumentParser()
    reproduce.add_arguments(parser)
    command = ["--robot", "tomm", "--quick", "--out", str(tmp_path), "--policies", "hierarchical_sarnn"]
    reproduce.run(parser.parse_args(command))
    reproduce.run(parser.parse_args([*command, "--measured-input-weight", "0.3"]))
    timings = json.loads((tmp_path / "tomm" / "run.json").read_text())["timings_s"]
    assert (timings["figures_s"], timings["figures.measured_input_weight_0.3_s"]) == (180.0, 530.0)


def test_figures_runs_its_policy_with_the_filter_weights_asked_for(tmp_path, untrained_tomm_checkpoint, monkeypatch):
    import argparse

    from lerobot_hdpl import figures

    checkpoint, _ = untrained_tomm_checkpoint(tmp_path)
    parser = argparse.ArgumentParser()
    figures.add_arguments(parser)
    args = parser.parse_args(["--policy", str(checkpoint), "--robot", "tomm", "--measured-point-weight", "0.3"])
    policy, *_ = figures.load_policy(checkpoint, figures.filter_weight_overrides(args))
    own, *_ = figures.load_policy(checkpoint)
    assert (policy.config.measured_point_weight, own.config.measured_point_weight) == (0.3, None)
    assert policy.config.measured_input_weight == own.config.measured_input_weight  # the one not asked for is kept
    with pytest.raises(ValueError, match=r"measured_input_weight must be in \[0, 1\]"):  # no command: the config's own
        figures.load_policy(checkpoint, {"measured_input_weight": 1.5})
    with pytest.raises(SystemExit, match=r"figures: measured_input_weight must be in \[0, 1\].*got 1.5"):
        figures.run(parser.parse_args(["--policy", str(checkpoint), "--robot", "tomm", "--measured-input-weight", "1.5"]))

    # Fig. 8's single_sarnn runs as reproduce's tables ran it: with the same weights.
    single_checkpoint, _ = untrained_tomm_checkpoint(tmp_path, "single_sarnn")
    loaded, real_load = {}, figures.load_policy

    class Loaded(Exception):
        """Raised at the first episode: both policies are loaded by then."""

    def record_load(path, overrides=None, command=None):
        loaded[path] = real_load(path, overrides, command)
        return loaded[path]

    monkeypatch.setattr(figures, "load_policy", record_load)
    monkeypatch.setattr(figures, "rollout", lambda *a, **kw: (_ for _ in ()).throw(Loaded()))
    with pytest.raises(Loaded):
        figures.run(parser.parse_args(["--policy", str(checkpoint), "--baseline", str(single_checkpoint), "--robot",
                                       "tomm", "--measured-point-weight", "0.3"]))
    assert {path: p.config.measured_point_weight for path, (p, *_) in loaded.items()} == {
        checkpoint: 0.3, single_checkpoint: 0.3}

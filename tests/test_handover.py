"""`lerobot-hdpl handover`: the demonstrator's plan phases, and who drives before and after the handover."""

from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import lerobot_hdpl  # noqa: F401  (registers everything)
from lerobot_hdpl.envs.airec import AirecBoxLiftEnv
from lerobot_hdpl.envs.expert import PLAN_PHASES
from lerobot_hdpl.experiments.closed_loop import GYM_IDS
from lerobot_hdpl.experiments.handover import handover_episode, handover_step, markdown, summarize


@pytest.mark.parametrize("make_env", [lambda: gym.make(GYM_IDS["tomm"], task="box_26cm"),
                                      lambda: AirecBoxLiftEnv(task="white")])
def test_both_demonstrators_plan_the_phases_in_order(make_env):
    env = make_env()
    env.reset(seed=4)
    steps = env.unwrapped.expert.phase_steps
    assert list(steps) == list(PLAN_PHASES)
    assert all(a < b for a, b in zip(list(steps.values()), list(steps.values())[1:]))
    assert 20 < steps["contact"] and steps["retract"] < env.unwrapped.robot.episode_steps
    assert steps["lift"] < handover_step(steps, "mid_lift") < steps["hold"]
    env.close()


def test_an_unknown_phase_is_refused_by_name():
    with pytest.raises(ValueError, match="'grasp'.*start"):
        handover_step({"lift": 50.0}, "grasp")


def frozen_demonstrator(env, phase):
    """A driver that, from the handover on, repeats the demonstrator's last command before it."""
    def drive(obs):
        sim = env.unwrapped
        return sim.expert.action(max(handover_step(sim.expert.phase_steps, phase) - 1, 0)).astype(np.float32)
    return drive


@pytest.mark.parametrize(("phase", "outcome", "grasped", "lifted", "reason"), [
    ("start", "fail", False, False, "never grasped"),   # frozen at home: never reaches
    ("lift", "fail", True, False, "not lifted"),        # frozen squeezing: the lift never starts
    ("mid_lift", "fail", True, True, "not put back"),   # frozen halfway up: held in the air to the end
    ("retract", "success", True, True, "put back"),     # the demonstrator did it all
])
def test_the_driver_takes_over_at_the_phase(phase, outcome, grasped, lifted, reason):
    env = gym.make(GYM_IDS["tomm"], task="box_26cm")
    result = handover_episode(env, frozen_demonstrator(env, phase), seed=1, phase=phase)
    env.close()
    assert (result["outcome"], result["both_grasped"], result["lifted"]) == (outcome, grasped, lifted), result
    assert reason in result["end_reason"]
    assert result["handover_step"] == 0 if phase == "start" else 20 < result["handover_step"] < 180


@pytest.mark.parametrize(("phase", "rises", "opens"), [("lift", True, False), ("release", False, True)])
def test_first_moves_tell_a_lift_from_a_release(phase, rises, opens):
    """With the demonstrator itself driving after the handover, its first moves are its plan's:
    handed the squeezed box it rises without opening; at the release it opens without rising."""
    env = gym.make(GYM_IDS["tomm"], task="box_26cm", render_mode=None)
    result = handover_episode(env, lambda obs: env.unwrapped.expert_action(), seed=1, phase=phase)
    env.close()
    assert result["outcome"] == "success"
    assert (result["rose_m"] > 0.03) is rises and abs(result["rose_m"]) < 0.15, result
    assert (result["opened_m"] > 0.03) is opens and result["opened_m"] > -0.01, result
    assert result["squeeze_at_handover_n"] > 3.0, result  # handed a box the hands hold


def test_an_episode_ended_before_the_handover_reports_no_squeeze():
    """A demonstrator squeezing 6 cm into the box trips TOMM's 30 N limit before the hold begins."""
    env = gym.make(GYM_IDS["tomm"], task="box_26cm", render_mode=None, squeeze_depth_m=(0.06, 0.06))
    result = handover_episode(env, lambda obs: env.unwrapped.expert_action(), seed=1, phase="hold")
    env.close()
    assert result["outcome"] == "force_error" and result["squeeze_at_handover_n"] is None, result
    row = summarize([{**result, "rose_m": None, "opened_m": None}], "tomm")[0]
    assert row["squeeze_at_handover_n_median"] is None and "| hold |" in markdown([row], "tomm", "box_26cm", "x")


def test_summary_counts_outcomes_per_phase_in_order():
    episodes = [{"phase": "lift", "handover_step": 55, "outcome": "fail", "both_grasped": True, "lifted": False,
                 "squeeze_at_handover_n": 7.0, "rose_m": 0.001, "opened_m": 0.08},
                {"phase": "lift", "handover_step": 59, "outcome": "force_error", "both_grasped": True, "lifted": False,
                 "squeeze_at_handover_n": 9.5, "rose_m": 0.003, "opened_m": 0.06},
                {"phase": "start", "handover_step": 0, "outcome": "success", "both_grasped": True, "lifted": True,
                 "squeeze_at_handover_n": 0.0, "rose_m": None, "opened_m": None}]
    rows = summarize(episodes, "tomm")
    assert [r["phase"] for r in rows] == ["lift", "start"]
    assert rows[0] == {"phase": "lift", "trials": 2, "handover_step_median": 57.0, "success": 0,
                      "force_error": 1, "fail": 1, "both_grasped": 2, "lifted": 0, "squeeze_at_handover_n_median": 8.25,
                      "rose_m_median": pytest.approx(0.002), "opened_m_median": pytest.approx(0.07)}
    assert rows[1]["rose_m_median"] is None and rows[1]["opened_m_median"] is None
    table = markdown(rows, "tomm", "box_22cm", "ckpt")
    header, rule = table.splitlines()[2:4]
    assert header.count("|") == rule.count("|") == 11
    assert "| lift | 57 | 0/2 | 1/2 | 1/2 | 2 | 0 | 8.2 | 0.2 | 7.0 |" in table
    assert "| start | 0 | 1/1 | 0/1 | 0/1 | 1 | 1 | 0.0 | - | - |" in table


def test_the_command_writes_its_tables_from_a_checkpoint(tmp_path, untrained_tomm_checkpoint):
    """`lerobot-hdpl handover` on an untrained hierarchical_sarnn checkpoint made from a collect dataset."""
    import json

    from lerobot_hdpl import cli

    ckpt, root = untrained_tomm_checkpoint(tmp_path)
    with pytest.raises(ValueError, match="--trials"):
        cli.main(["handover", "--policy", str(ckpt), "--robot", "tomm", "--trials", "0"])
    out = tmp_path / "handover"
    assert cli.main(["handover", "--policy", str(ckpt), "--robot", "tomm", "--phases", "start", "retract",
                     "--trials", "2", "--seed", "1000", "--out", str(out)]) == 0
    result = json.loads((out / "handover.json").read_text())
    assert result["task"] == "box_22cm" and result["ease_grip"] is False and result["policy_overrides"] == {}
    assert result["ease_grip_why"] == "no collect record of the policy's training dataset tells otherwise"
    assert [(e["phase"], e["seed"]) for e in result["episodes"]] == [
        ("start", 1000), ("start", 1001), ("retract", 1000), ("retract", 1001)]
    start, retract = result["phases"]
    assert start["handover_step_median"] == 0 and retract["handover_step_median"] > 100
    assert retract["lifted"] == 2  # the demonstrator lifted the box before the policy took over
    assert "| retract |" in (out / "handover.md").read_text() and (out / "handover.png").stat().st_size > 1000

    # trained (say) on that firm dataset, and asked for the eased demonstrator all the same
    _checkpoint_trained_on(ckpt, str(root))
    assert cli.main(["handover", "--policy", str(ckpt), "--robot", "tomm", "--phases", "lift", "--trials", "1",
                     "--ease-grip", "--squeeze-depth-mm", "30", "30", "--measured-input-weight", "0.4",
                     "--out", str(out)]) == 0
    result = json.loads((out / "handover.json").read_text())
    assert result["policy_overrides"] == {"measured_input_weight": 0.4}  # run as lerobot-eval would with it
    assert result["squeeze_depth_m"] == [0.03, 0.03] and result["eased_grip_depth_m"] == 0.003  # firm data: default
    assert result["phases"][0]["squeeze_at_handover_n_median"] > 12  # the default 14-24 mm squeeze: about 9 N
    assert result["ease_grip"] is True
    assert result["ease_grip_why"] == f"as asked, unlike the policy's training demonstrations in {root}"
    with pytest.raises(SystemExit, match=r"handover: measured_input_weight must be in \[0, 1\].*got 1.5"):
        cli.main(["handover", "--policy", str(ckpt), "--robot", "tomm", "--measured-input-weight", "1.5",
                  "--out", str(out)])

    # trained on guarded-close demonstrations, steady and hesitant: the handover's demonstrator
    # closes as they did, so the hesitant one reaches the lift later on the same seed
    lift_steps = {}
    for name, hesitation in (("steady", 0.0), ("hesitant", 10.0)):
        _collect_record(tmp_path / name, ease_grip=True, guarded_close=True, close_hesitation_steps=hesitation)
        _checkpoint_trained_on(ckpt, str(tmp_path / name))
        assert cli.main(["handover", "--policy", str(ckpt), "--robot", "tomm", "--phases", "lift", "--trials", "1",
                         "--out", str(out)]) == 0
        result = json.loads((out / "handover.json").read_text())
        assert (result["guarded_close"], result["close_hesitation_steps"]) == (True, hesitation)
        assert result["ease_grip"] is True and result["eased_grip_depth_m"] == 0.003
        lift_steps[name] = result["episodes"][0]["handover_step"]
    assert lift_steps["hesitant"] > lift_steps["steady"]


def _checkpoint_trained_on(ckpt, root, output_dir=None):
    """`ckpt` with the train_config.json lerobot-train would write for a run on the dataset in `root`."""
    import json

    ckpt.mkdir(parents=True, exist_ok=True)
    config = {"dataset": {"repo_id": "hdpl/tomm_box_lift", "root": root}, "output_dir": output_dir}
    (ckpt / "train_config.json").write_text(json.dumps(config))
    return ckpt


def _collect_record(root, **fields):
    import json

    from lerobot_hdpl.datasets.collect import PROTOCOL_FILE

    (root / "meta").mkdir(parents=True)
    (root / "meta" / PROTOCOL_FILE).write_text(json.dumps({"robot": "tomm", **fields}))


def test_the_demonstrator_grip_follows_the_policy_training_data_unless_asked(tmp_path, monkeypatch):
    from lerobot_hdpl.experiments.handover import demonstrator_ease_grip
    from lerobot_hdpl.experiments.training_data import trained_on_eased_grip

    _collect_record(tmp_path / "eased", ease_grip=True)
    _collect_record(tmp_path / "old")  # recorded before collect had --ease-grip: firm
    (tmp_path / "recorded" / "meta").mkdir(parents=True)  # lerobot-record's: no collect record
    monkeypatch.chdir(tmp_path)  # relative roots read from here, as lerobot-train read them
    assert trained_on_eased_grip(_checkpoint_trained_on(tmp_path / "ckpt", "eased")) == (True, Path("eased"))
    old = _checkpoint_trained_on(tmp_path / "ckpt", str(tmp_path / "old"))
    assert trained_on_eased_grip(old) == (False, tmp_path / "old")
    for unknown in ("recorded", "missing"):
        assert trained_on_eased_grip(_checkpoint_trained_on(tmp_path / "ckpt", unknown)) is None
    assert trained_on_eased_grip(tmp_path / "no_train_config") is None

    eased = _checkpoint_trained_on(tmp_path / "ckpt", "eased")
    assert demonstrator_ease_grip(None, eased) == (True, "as the policy's training demonstrations in eased")
    assert demonstrator_ease_grip(False, eased) == (False, "as asked, unlike the policy's training demonstrations in eased")
    assert demonstrator_ease_grip(True, eased) == (True, "as asked")
    assert demonstrator_ease_grip(None, tmp_path / "no_train_config")[0] is False


def test_the_demonstrator_settings_are_those_the_training_demonstrations_were_recorded_with(tmp_path):
    from lerobot_hdpl.experiments.training_data import demonstrator_settings

    _collect_record(tmp_path / "guarded", ease_grip=True, eased_grip_depth_m=-0.01, guarded_close=True)
    _collect_record(tmp_path / "firm")  # recorded before either setting: the plain demonstrator
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "a", str(tmp_path / "guarded"))) == {
        "ease_grip": True, "guarded_close": True, "eased_grip_depth_m": -0.01}
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "b", str(tmp_path / "firm"))) == {
        "ease_grip": False, "guarded_close": False}
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "c", str(tmp_path / "missing"))) == {}
    _collect_record(tmp_path / "old_eased", ease_grip=True)  # recorded before the depth was a setting
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "e", str(tmp_path / "old_eased"))) == {
        "ease_grip": True, "guarded_close": False, "eased_grip_depth_m": 0.003}
    _collect_record(tmp_path / "hesitant", ease_grip=False, guarded_close=True, close_hesitation_steps=10.0)
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "d", str(tmp_path / "hesitant"))) == {
        "ease_grip": False, "guarded_close": True, "close_hesitation_steps": 10.0}
    _collect_record(tmp_path / "by_force", ease_grip=True, guarded_close=True, squeeze_by_force=True)
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "f", str(tmp_path / "by_force"))) == {
        "ease_grip": True, "guarded_close": True, "eased_grip_depth_m": 0.003, "squeeze_by_force": True}
    _collect_record(tmp_path / "light", ease_grip=True, guarded_close=True, squeeze_depth_m=[0.008, 0.024])
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "g", str(tmp_path / "light"))) == {
        "ease_grip": True, "guarded_close": True, "eased_grip_depth_m": 0.003, "squeeze_depth_m": (0.008, 0.024)}
    _collect_record(tmp_path / "staying", ease_grip=False, guarded_close=True, stay_after_release=True)
    assert demonstrator_settings(_checkpoint_trained_on(tmp_path / "h", str(tmp_path / "staying"))) == {
        "ease_grip": False, "guarded_close": True, "stay_after_release": True}


def test_a_relative_root_is_found_from_another_working_directory(tmp_path, monkeypatch):
    """lerobot-train ran in `run/` with relative --dataset.root and --output_dir; handover runs elsewhere."""
    from lerobot_hdpl.experiments.training_data import trained_on_eased_grip

    run = tmp_path / "run"
    _collect_record(run / "data" / "eased", ease_grip=True)
    step = run / "outputs" / "train" / "hier" / "checkpoints" / "002000" / "pretrained_model"
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    _checkpoint_trained_on(step, "data/eased", output_dir="outputs/train/hier")
    assert trained_on_eased_grip(step) == (True, run / "data" / "eased")
    # the same path relative to here, through lerobot-train's `last` link
    (run / "outputs" / "train" / "hier" / "checkpoints" / "last").symlink_to("002000")
    assert trained_on_eased_grip(Path("../run/outputs/train/hier/checkpoints/last/pretrained_model"))[0] is True
    # an output_dir that is not where the checkpoint lies tells nothing about the training folder
    _checkpoint_trained_on(step, "data/eased", output_dir="outputs/train/other")
    assert trained_on_eased_grip(step) is None
    _checkpoint_trained_on(step, "data/eased", output_dir=str(run / "outputs" / "train" / "hier"))
    assert trained_on_eased_grip(step) is None


def test_a_dataset_without_root_is_looked_up_in_the_local_lerobot_cache(tmp_path, monkeypatch):
    from lerobot_hdpl.experiments import training_data

    _collect_record(tmp_path / "cache" / "hdpl" / "tomm_box_lift", ease_grip=True)
    monkeypatch.setattr("lerobot.utils.constants.HF_LEROBOT_HOME", tmp_path / "cache")
    assert training_data.trained_on_eased_grip(_checkpoint_trained_on(tmp_path / "ckpt", None)) == (
        True, tmp_path / "cache" / "hdpl" / "tomm_box_lift")


def test_a_demonstrator_without_phases_is_refused_by_name():
    class Planless:
        def action(self, step):
            return np.zeros(6)

    env = gym.make(GYM_IDS["tomm"], task="box_26cm")
    env.unwrapped.reset(seed=0)
    original_reset = env.unwrapped.reset

    def reset_with_planless(**kwargs):
        out = original_reset(**kwargs)
        env.unwrapped.expert = Planless()
        return out

    env.unwrapped.reset = reset_with_planless
    with pytest.raises(ValueError, match="Planless plans no phase_steps"):
        handover_episode(env, lambda obs: np.zeros(6, np.float32), seed=0, phase="lift")
    env.close()

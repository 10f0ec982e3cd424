"""`lerobot-hdpl reproduce`: the paper's comparison (Table I / Table II) in one command.

    lerobot-hdpl reproduce --robot tomm|airec [--trials N] [--quick] [--out DIR]

1. records the paper's demonstration set with `lerobot-hdpl collect` (or reuses it),
2. trains `hierarchical_sarnn` and `single_sarnn` on the same data, with the same budget and
   seed, through the installed `lerobot-train` (and, with `--policies ... act diffusion`, LeRobot's
   own ACT and Diffusion Policy on the same data and seed, with their own recipe),
3. evaluates each through the installed `lerobot-eval` on every test condition of the paper,
4. writes the table (Markdown + JSON, the paper's numbers beside ours) under `--out`, and the
   comparison of all policies run so far (parameters, training time, latency, success),
5. draws Figs. 5-8, the hands' lift heights and the box's sideways drift (with a push test) from
   the hierarchical checkpoint (`lerobot-hdpl figures`; Fig. 8 when the run has single_sarnn too),
6. with `--learning-curve`, evaluates every saved SARNN checkpoint the same way (success vs steps),
7. with `--validation-trials N`, evaluates every saved SARNN checkpoint on N trials per condition of
   seeds of their own first, and makes the tables and figures from the best save instead of the last.

Every step is resumable: a finished dataset, training or evaluation is not redone. Asking a finished
folder for more training steps continues its runs, and redoes what was made from the older saves.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from lerobot_hdpl.datasets.collect import (
    DEMONSTRATION_DEFAULTS,
    PROTOCOLS,
    add_demonstration_arguments,
    demonstration_flags,
    demonstration_options,
    protocol_for,
    squeeze_depth_m,
)
from lerobot_hdpl.datasets.collect import default_repo_id as dataset_repo_id
from lerobot_hdpl.datasets.validation import recorded_episodes
from lerobot_hdpl.experiments.baselines import BASELINE_POLICIES, baseline_train_arguments
from lerobot_hdpl.experiments.budgets import BUDGETS, SARNN_FIELD_OVERRIDES, Budget
from lerobot_hdpl.experiments.comparison import cached_profile, comparison_rows, write_comparison
from lerobot_hdpl.experiments.learning_curve import evaluate_curve, pick_save, saved_checkpoints, write_learning_curve
from lerobot_hdpl.experiments.pipeline import (
    DONE_MARKER,
    RecipeMismatch,
    checkpoint_id,
    console_script,
    evaluate,
    evaluation_finished,
    flag_values,
    interrupted_at_step,
    made_from,
    run_logged,
    subprocess_threads,
    train,
    training_finished,
)
from lerobot_hdpl.experiments.tables import PAPER_TRIALS, TEST_TASKS, UNTAUGHT_TASK, ConditionResult, markdown_table, write_tables
from lerobot_hdpl.figures import COMPARISON_FIGURE, FIGURE_FILES, FIGURE_RECORDS

POLICIES = ("hierarchical_sarnn", "single_sarnn")
"""The paper's comparison; the default of --policies."""
ALL_POLICIES = POLICIES + BASELINE_POLICIES
TABLE_NAMES = {"tomm": "table1_tomm", "airec": "table2_airec"}
# With --temperature-anneal-from: the share of the steps trained at the soft start, then the share the
# anneal to the final temperature takes; the rest trains at the final one, as inference runs.
ANNEAL_HOLD_FRACTION = 0.35
ANNEAL_FRACTION = 0.2
VALIDATION_SEED_OFFSET = 100_000
"""--validation-trials run from --seed plus this: seeds that no table, learning curve or 50-trial check uses."""
PICKED_SAVE_DIR = "picked_save"
"""With --validation-trials, the tables, comparison and figures of the picked saves go into this subfolder."""


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase

    parser.add_argument("--robot", choices=sorted(TEST_TASKS), required=True, help="which experiment: tomm (Table I) or airec (Table II)")
    parser.add_argument("--trials", type=int, default=None, help=f"evaluation episodes per condition (default {PAPER_TRIALS}, as the paper)")
    parser.add_argument("--quick", action="store_true", help="toy-scale smoke test of the whole pipeline (numbers are not results)")
    parser.add_argument("--budget", choices=sorted(BUDGETS), default=None, help="training/eval budget preset (default: full, or quick with --quick)")
    parser.add_argument("--steps", type=int, default=None,
                        help="override the budget's lerobot-train steps per SARNN policy (more than a finished run "
                             "in --out has continues it, at its schedule's final learning rate; its evaluations are redone)")
    parser.add_argument("--input-noise-std", type=float, default=None,
                        help="override the budget's training input noise of both SARNN policies (default: the policies' own, "
                             f"{SarnnConfigBase.input_noise_std:g} as the reference's); a folder trained with another value is "
                             "refused: give it its own --out")
    parser.add_argument("--state-noise-std", type=float, default=None,
                        help="override the training noise on the SARNN states alone, keeping --input-noise-std on the "
                             "images (default: the same noise on both, as the reference); a folder trained otherwise is refused")
    parser.add_argument("--state-feedback-weight", type=float, default=None,
                        help="train both SARNN policies on a mix of the measured state and their own prediction of it "
                             "from the step before, this share their own (default 0: teacher forcing, as the reference); "
                             "a folder trained otherwise is refused")
    parser.add_argument("--state-feedback-motion-weight", type=float, default=None,
                        help="the --state-feedback-weight share for each side's motion entries alone (its first "
                             "state entries: TOMM's hand xyz, AIREC's joints), touch keeping --state-feedback-weight; 0 "
                             "trains on measured joints and fed-back touch, as --measured-motion-weight 1 evaluates "
                             "(default: --state-feedback-weight); a folder trained otherwise is refused")
    parser.add_argument("--action-offset-from-state", action="store_true", default=None,
                        help="train both SARNN policies to read their commands out as offsets from the measured hand "
                             "or joints (`--policy.action_offset_from_state=true`; default: the command itself, as the "
                             "reference); a folder trained otherwise is refused")
    parser.add_argument("--action-offset-entries", type=int, nargs="+", default=None,
                        help="with --action-offset-from-state: only these entries of each side's command are offsets, "
                             "the others positions (TOMM: 1, the sideways y the hands close along; default: all); "
                             "a folder trained otherwise is refused")
    add_demonstration_arguments(parser, passed_on=True)
    parser.add_argument("--temperature", type=float, default=None,
                        help="override the spatial-softmax temperature of both SARNN policies (default: the policies' own, "
                             f"{SarnnConfigBase.temperature:g} as the reference's); a folder trained with another value is "
                             "refused: give it its own --out")
    parser.add_argument("--temperature-anneal-from", type=float, default=None,
                        help="train both SARNN policies at this spatial-softmax temperature for the first "
                             f"{ANNEAL_HOLD_FRACTION:.0%}% of the steps, then anneal it geometrically to --temperature over the next "
                             f"{ANNEAL_FRACTION:.0%}% (default: no anneal, the reference); a folder trained otherwise is refused")
    parser.add_argument("--measured-input-weight", type=float, default=None,
                        help="also evaluate both SARNN policies with --policy.measured_input_weight=W (EIPL's input_param: "
                             f"W x measured + (1 - W) x predicted inputs; default: the policies' {SarnnConfigBase.measured_input_weight:g}); "
                             "the tables and figures go to <out>/<robot>/measured_input_weight_W/, beside the default ones")
    parser.add_argument("--measured-point-weight", type=float, default=None,
                        help="also evaluate both SARNN policies with --policy.measured_point_weight=P: the attention "
                             "points' own filter weight, apart from the sensors' (default: --measured-input-weight's); "
                             "with both flags the tables and figures go to <out>/<robot>/measured_input_weight_W_measured_point_weight_P/")
    parser.add_argument("--measured-motion-weight", type=float, default=None,
                        help="also evaluate both SARNN policies with --policy.measured_motion_weight=M: the motion "
                             "entries' own filter weight (TOMM hand xyz, AIREC joints), apart from touch's (default: "
                             "--measured-input-weight's); its folder's name ends in _measured_motion_weight_M")
    parser.add_argument("--baseline-steps", type=int, default=None, help="override the budget's lerobot-train steps of ACT / Diffusion")
    parser.add_argument("--policies", nargs="+", choices=ALL_POLICIES, default=list(POLICIES),
                        help="which policies to train and evaluate (finished ones are reused, not redone)")
    parser.add_argument("--seed", type=int, default=1000,
                        help="seed of data collection, training (unless --train-seed) and evaluation")
    parser.add_argument("--train-seed", type=int, default=None,
                        help="seed of the trainings alone (default: --seed), so that the same demonstrations and trials "
                             "meet another training; a folder trained with another seed is refused")
    parser.add_argument("--out", type=Path, default=Path("outputs/reproduce"), help="output folder (datasets, runs, tables)")
    parser.add_argument("--eval-batch-size", type=int, default=1, help="parallel envs in lerobot-eval")
    parser.add_argument("--quiet", action="store_true", help="do not stream lerobot-train / lerobot-eval output")
    parser.add_argument("--learning-curve", action="store_true",
                        help="also evaluate every saved SARNN checkpoint the same way: learning_curve_<robot>.png/.json")
    parser.add_argument("--validation-trials", type=int, default=None,
                        help="pick each SARNN policy's save on this many trials per condition from seeds of their own "
                             f"(--seed + {VALIDATION_SEED_OFFSET}), then make the tables, comparison and figures from "
                             f"it, into <report folder>/{PICKED_SAVE_DIR}/ (default: the last save)")
    parser.add_argument("--jobs", type=int, default=None,
                        help="policies trained at once, the cores split between them (default: one per core, "
                             "at most one per policy)")


def sarnn_recipe(robot: str, budget: Budget) -> dict[str, object]:
    """The training settings both SARNN policies share that do not depend on the step count, keyed as
    in lerobot-train's saved config: a finished run trained with other ones is not reused."""
    from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import SarnnConfigBase

    defaults = {f.name: f.default for f in dataclasses.fields(SarnnConfigBase)}
    overridden = {f"policy.{field}": defaults[field] if getattr(budget, field) is None else getattr(budget, field)
                  for field in SARNN_FIELD_OVERRIDES}
    return {
        "batch_size": budget.batch_size,
        "policy.sequence_length": PROTOCOLS[robot].frames,
        "policy.start_at_episode_start": True,
        "policy.optimizer_lr": budget.learning_rate,
        "policy.image_loss_pair_fraction": budget.image_loss_pair_fraction,
        "policy.activation_checkpointing": budget.activation_checkpointing,
        **overridden,
    }


def train_arguments(robot: str, budget: Budget) -> list[str]:
    """lerobot-train flags both policies share: whole episodes from their first frame (full BPTT),
    the point loss ramped in over the first third of training (and, when asked, the spatial-softmax
    temperature annealed over the steps the ANNEAL_* fractions give), the local dataset read offline."""
    recipe = flag_values({key: value for key, value in sarnn_recipe(robot, budget).items() if value is not None})
    anneal = ([f"--policy.temperature_hold_steps={round(ANNEAL_HOLD_FRACTION * budget.steps)}",
               f"--policy.temperature_anneal_steps={max(1, round(ANNEAL_FRACTION * budget.steps))}"]
              if budget.temperature_anneal_from is not None else [])
    return [
        *(f"--{key}={value}" for key, value in recipe.items() if key.startswith("policy.")),
        f"--policy.point_loss_ramp_steps={max(1, budget.steps // 3)}",
        *anneal,
        f"--policy.scheduler_decay_steps={budget.steps if budget.cosine_decay else 0}",
        "--dataset.revision=main",
        f"--log_freq={max(1, min(50, budget.steps // 10))}",
    ]


def reproduce(robot: str, budget: Budget, out: Path, policies: tuple[str, ...] | list[str] = POLICIES, seed: int = 1000,
              eval_batch_size: int = 1, quiet: bool = False, jobs: int | None = None,
              learning_curve: bool = False, sarnn_overrides: dict[str, object] | None = None,
              demonstrations: dict[str, object] | None = None, train_seed: int | None = None,
              validation_trials: int | None = None) -> list[ConditionResult]:
    """Run the whole experiment for one robot; returns one result per (policy, condition).

    `sarnn_overrides` are inference settings of the two SARNN policies (`measured_input_weight`,
    `measured_point_weight`, `measured_motion_weight`) that their evaluations, learning curves and figures run with
    (`--policy.<field>=<value>` of lerobot-eval), into a folder of their own (`<settings>/`:
    evaluations, tables, comparison, curve, figures), beside the default ones of the same checkpoints.
    `demonstrations` are how the dataset is recorded where it differs from the paper's plain
    demonstrations (`collect.demonstration_options`: DART noise, eased grips, closing by touch, wider
    placement, more demonstrations, deeper squeezes...), passed on to `lerobot-hdpl collect` as its
    flags (`collect.demonstration_flags`) and written to run.json; the evaluations keep the env's own
    settings.
    `train_seed` seeds the trainings alone (None: `seed`, which also seeds the recording and the
    trials), so that one dataset and one set of trials can meet several trainings.
    `validation_trials` (per condition, from seed + VALIDATION_SEED_OFFSET) pick each SARNN policy's save
    (`learning_curve.pick_save`) that the tables, comparison and figures, in `<report>/picked_save/`, are
    made from; the choice and every save's counts go to `<report>/validation/validation_<robot>.json`.
    """
    out = out / robot
    train_seed = seed if train_seed is None else train_seed
    timings: dict[str, float] = {}
    # A resumed run skips finished steps; keep the times they took when they ran.
    previous_run = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else {}
    previous = previous_run.get("timings_s", {})

    # Per policy, the step its recorded training time counts from, where that is not 0; a reused or
    # continued run keeps what was recorded for it, as its time does.
    timed_from_step: dict[str, int] = dict(previous_run.get("train_timed_from_step", {}))
    # Per policy, the torch threads its training ran on (None: torch's default, the machine's cores):
    # one thread against two parts two trainings of the same seed within 20 steps, so a run is
    # repeated by its seed and this together.
    train_threads: dict[str, int | None] = dict(previous_run.get("train_threads", {}))

    run_record = out / "run.json"
    record_lock = threading.Lock()  # parallel trainings time themselves (and run.json) from their own threads

    def record_run(settings: dict[str, object] | None = None) -> None:
        """Write run.json: the times so far over what it holds, or with `settings` the whole record."""
        with record_lock:
            record = settings if settings is not None else (
                json.loads(run_record.read_text()) if run_record.exists() else {})
            record = record | {"timings_s": previous | timings, "train_timed_from_step": timed_from_step,
                               "train_threads": train_threads}
            run_record.parent.mkdir(parents=True, exist_ok=True)
            run_record.write_text(json.dumps(record, indent=2))

    def timed(key: str, done_before: bool, start: float) -> None:
        timings[key] = previous[key] if done_before and key in previous else time.perf_counter() - start
        record_run()  # at once, not only at the end: a run killed in a long training keeps its collect time

    start = time.perf_counter()
    dataset_root = out / "dataset"
    demonstrations = demonstrations or {}
    protocol = protocol_for(robot, demonstrations.get("demos_per_condition"))
    n_episodes = protocol.n_episodes if budget.episodes is None else budget.episodes
    # collect resumes a folder of its protocol (and refuses any other), so it runs either way.
    reusing = (recorded_episodes(dataset_root) or 0) >= n_episodes
    print(f"[reproduce] {robot}: " + (f"reusing the {n_episodes} demonstrations in {dataset_root}"
                                      if reusing else
                                      f"recording {n_episodes} demonstrations into {dataset_root}"), flush=True)
    run_logged([console_script("lerobot-hdpl"), "collect", "--robot", robot, "--root", str(dataset_root),
                "--repo-id", dataset_repo_id(robot), "--seed", str(seed), "--episodes", str(n_episodes),
                *demonstration_flags(demonstrations)],
               out / "collect.log", quiet=quiet)
    timed("collect_s", reusing, start)

    jobs = max(1, min(len(policies), jobs or os.cpu_count() or 1))
    threads = max(1, (os.cpu_count() or 1) // jobs) if jobs > 1 else None

    def budget_steps(policy: str) -> int:
        return budget.baseline_steps if policy in BASELINE_POLICIES else budget.steps

    def train_policy(policy: str) -> Path:
        start, done_before = time.perf_counter(), training_finished(out / "train" / policy, budget_steps(policy))
        # A finished run asked for more steps continues: its time is what it took before plus now.
        continued = not done_before and (out / "train" / policy / DONE_MARKER).exists()
        earlier_s = previous.get(f"train_{policy}_s", 0.0) if continued else 0.0
        if not done_before:
            with record_lock:
                train_threads[policy] = subprocess_threads(threads)
        # An interrupted run resumes from its last save, and the time before that save died with the
        # process that spent it: the recorded time then covers the steps from that save on.
        if not (done_before or continued):
            step = interrupted_at_step(out / "train" / policy)
            with record_lock:  # the other training's thread may be writing run.json from it
                timed_from_step.pop(policy, None)
                if step is not None:
                    timed_from_step[policy] = step
        if policy in BASELINE_POLICIES:
            batch_size, extra_args = budget.baseline_batch_size, baseline_train_arguments(policy, budget)
            recipe = {"batch_size": batch_size}
        else:
            batch_size, extra_args, recipe = budget.batch_size, train_arguments(robot, budget), sarnn_recipe(robot, budget)
        steps = budget_steps(policy)
        # One write per line, newline included: print's separate write of the end let the parallel
        # runs' lines run together.
        print(f"[reproduce] {robot}: training {policy} for {steps} steps (batch {batch_size})"
              + (f", {threads} thread(s), in parallel; log: {out / 'train' / f'{policy}.train.log'}" if jobs > 1 else "")
              + "\n", end="", flush=True)
        checkpoint = train(policy, dataset_repo_id(robot), dataset_root, out / "train" / policy,
                           steps=steps, batch_size=batch_size, seed=train_seed, quiet=quiet, extra_args=extra_args,
                           echo_prefix=policy if jobs > 1 else None, threads=threads,
                           # A baseline save is hundreds of MB; a SARNN one is ~1 MB, and its
                           # intermediate checkpoints give closed-loop learning curves.
                           keep_only_last=policy in BASELINE_POLICIES, recipe=recipe)
        timed(f"train_{policy}_s", done_before, start - earlier_s)
        return checkpoint

    # Two small recurrent models on two cores train faster side by side, one thread each, than one
    # after the other on two threads: 2-episode steps ran ~20% more steps/s in total that way here.
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        checkpoints = dict(zip(policies, pool.map(train_policy, policies), strict=True))

    # Evaluations with other SARNN inference settings sit beside the default ones: the SARNN
    # evaluations, tables, comparison and curve under out/<settings>/, the baselines' shared.
    override_flags = flag_values(sarnn_overrides)
    variant = "_".join(f"{k}_{v}" for k, v in override_flags.items())
    report_dir = out / variant if variant else out
    key_suffix = f".{variant}" if variant else ""  # run.json keeps such a run's times beside the default's

    # With validation trials each SARNN policy's save is picked on seeds of their own, and what is made
    # from the picked saves goes into a subfolder: the last saves' tables stay as they were.
    sarnn_policies = [p for p in policies if p in POLICIES]  # the baselines keep only their last save
    curve_dir = report_dir
    picked: dict[str, int] = {}
    picked_note = ""
    if validation_trials and sarnn_policies:
        validation_seed = seed + VALIDATION_SEED_OFFSET
        points = []
        for policy in sarnn_policies:
            mine = evaluate_curve(policy, robot, out / "train" / policy, TEST_TASKS[robot], validation_trials,
                                  validation_seed, report_dir / "validation", [], quiet=quiet,
                                  policy_overrides=sarnn_overrides, label=f"validation ({validation_trials} trials)")
            best = pick_save(mine)
            picked[policy] = best.step
            checkpoints[policy] = dict(saved_checkpoints(out / "train" / policy))[best.step]
            points += mine
            print(f"[reproduce] {robot}: {policy} picks its step-{best.step} save, {best.successes} of {best.trials} "
                  f"validation trials (seeds from {validation_seed})", flush=True)
        write_learning_curve(robot, points, report_dir / "validation", stem="validation", picked=picked,
                             what=f"validation success (seeds from {validation_seed})")
        report_dir = report_dir / PICKED_SAVE_DIR
        key_suffix += f".{PICKED_SAVE_DIR}"
        picked_note = (f"Saves picked on {validation_trials} validation trials per condition (seeds from "
                       f"{validation_seed}): " + ", ".join(f"{p} step {step}" for p, step in picked.items()) + ".")

    def eval_dir(policy: str) -> Path:
        return (report_dir if policy in POLICIES else out) / "eval" / policy

    results = []
    for policy in policies:
        overrides = sarnn_overrides if policy in POLICIES else None
        for task in TEST_TASKS[robot]:
            start = time.perf_counter()
            done_before = evaluation_finished(eval_dir(policy) / task, checkpoints[policy], flag_values(overrides),
                                              budget.trials)
            print(f"[reproduce] {robot}: evaluating {policy} on {task}, {budget.trials} trials", flush=True)
            result = evaluate(checkpoints[policy], robot, policy, task, budget.trials, seed, eval_dir(policy) / task,
                              batch_size=eval_batch_size, quiet=quiet, policy_overrides=overrides)
            timed(f"eval_{policy}_{task}{key_suffix if policy in POLICIES else ''}_s", done_before, start)
            results.append(result)
            print(f"[reproduce] {policy} on {task}: {result.counts()}", flush=True)

    filter_note = ("The SARNN policies were evaluated with "
                   + ", ".join(f"`--policy.{k}={v}`" for k, v in override_flags.items()) + ".") if variant else ""
    note = " ".join(part for part in (filter_note, picked_note) if part)
    md_path, json_path = write_tables(results, report_dir, TABLE_NAMES[robot], note=note)
    if learning_curve:
        points = [point for policy in sarnn_policies
                  for point in evaluate_curve(policy, robot, out / "train" / policy, TEST_TASKS[robot], budget.trials,
                                              seed, curve_dir / "curve", results, quiet=quiet,
                                              policy_overrides=sarnn_overrides, final_checkpoint=checkpoints[policy])]
        print(f"[reproduce] learning curve: {' '.join(map(str, write_learning_curve(robot, points, curve_dir)))}")
    print(f"[reproduce] {robot}: timing select_action of each policy over one closed-loop episode", flush=True)
    profiles = {policy: cached_profile(checkpoints[policy], policy, robot, UNTAUGHT_TASK[robot], seed,
                                       out / "eval" / policy / "profile.json") for policy in policies}
    rows = comparison_rows(results, profiles, {p: timings.get(f"train_{p}_s") for p in policies}, timed_from_step)
    comparison_md, _, _ = write_comparison(robot, rows, TEST_TASKS[robot], report_dir)
    # The figures run the SARNN policies as the tables did, and sit beside them.
    figures_s = (draw_figures(report_dir, robot, checkpoints, seed, budget, quiet, override_flags)
                 if "hierarchical_sarnn" in checkpoints else None)
    if figures_s is not None:
        timings[f"figures{key_suffix}_s"] = figures_s
    # A run of some policies keeps what earlier runs into the same folder recorded of the others.
    run_policies = list(dict.fromkeys([*previous_run.get("policies", []), *policies]))
    record_run({"robot": robot, "budget": budget.__dict__, "seed": seed, "train_seed": train_seed,
                **DEMONSTRATION_DEFAULTS, **demonstrations, "demos_per_condition": protocol.demos_per_condition,
                "policies": run_policies,
                **({"validation_trials": validation_trials, "picked_saves": picked} if picked else {})})
    print(markdown_table(results))
    print(comparison_md.read_text())
    print(f"[reproduce] tables: {md_path} {json_path} {comparison_md}")
    return results


def draw_figures(out: Path, robot: str, checkpoints: dict[str, Path], seed: int, budget: Budget,
                 quiet: bool, override_flags: dict[str, str] | None = None) -> float | None:
    """`lerobot-hdpl figures` into `out`/figures from this run's hierarchical checkpoint, and Fig. 8
    against its single_sarnn one when the run has it; `override_flags` (the tables' SARNN inference
    settings, by config field) become the figures' flags. Returns the seconds it took; None
    (nothing drawn) when what is there came from those saves."""
    figures = out / "figures"
    sources_path = figures / "checkpoints.json"
    sources = {p: checkpoint_id(checkpoints[p]) for p in POLICIES if p in checkpoints}
    single = checkpoints.get("single_sarnn")
    files = [f for f in FIGURE_FILES if single is not None or f != COMPARISON_FIGURE]
    drawn = [figures / f for f in (*files, *FIGURE_RECORDS)]  # a folder missing a newer one redraws
    drawn_from = json.loads(sources_path.read_text()) if sources_path.exists() else {}
    # A continued training redraws them (figures from before this list was kept: by their age).
    if all(f.exists() for f in drawn) and all(
            made_from(f, drawn_from.get(p), checkpoints[p]) for f in drawn for p in sources):
        return None
    start = time.perf_counter()
    command = [console_script("lerobot-hdpl"), "figures", "--robot", robot, "--policy", str(checkpoints["hierarchical_sarnn"])]
    if single is not None:
        command += ["--baseline", str(single)]
    elif (figures / COMPARISON_FIGURE).exists():
        # It shows an older hierarchical save than the figures about to be drawn.
        (figures / COMPARISON_FIGURE).unlink()
        print(f"[reproduce] {robot}: removed {figures / COMPARISON_FIGURE}, drawn from an earlier hierarchical_sarnn "
              "save; run with --policies hierarchical_sarnn single_sarnn to redraw it", flush=True)
    for field, value in (override_flags or {}).items():
        command += [f"--{field.replace('_', '-')}", str(value)]
    figure_episodes = 1 if budget.name == "quick" else 3
    run_logged([*command, "--episodes", str(figure_episodes), "--seed", str(seed), "--out", str(figures)],
               out / "figures.log", quiet=quiet)
    sources_path.write_text(json.dumps(sources, indent=2))
    return time.perf_counter() - start


def sarnn_eval_overrides(args: argparse.Namespace) -> dict[str, object]:
    """The SARNN inference settings asked for on the command line (none: the checkpoints' own)."""
    from lerobot_hdpl.policies.sarnn.configuration_sarnn_base import FILTER_WEIGHT_FIELDS, check_measured_input_weight

    overrides = {}
    for field in FILTER_WEIGHT_FIELDS:
        weight = getattr(args, field)
        if weight is None:
            continue
        try:
            check_measured_input_weight(weight, name=field)
        except ValueError as error:
            raise SystemExit(f"lerobot-hdpl reproduce: --{field.replace('_', '-')}: {error}") from None
        overrides[field] = weight
    return overrides


def check_sarnn_overrides(budget: Budget) -> None:
    """Refuse SARNN settings the policy config would refuse (a negative noise, a feedback weight
    outside [0, 1], ...) before anything is recorded or trained, with the config's own message."""
    from lerobot_hdpl.policies import HierarchicalSarnnConfig

    asked = {field: getattr(budget, field) for field in SARNN_FIELD_OVERRIDES if getattr(budget, field) is not None}
    try:
        HierarchicalSarnnConfig(device="cpu", **asked)
    except ValueError as error:
        raise SystemExit(f"lerobot-hdpl reproduce: {error}") from None


def run(args: argparse.Namespace) -> int:
    budget = BUDGETS[args.budget or ("quick" if args.quick else "full")]
    budget = dataclasses.replace(budget, steps=args.steps or budget.steps, trials=args.trials or budget.trials,
                                 baseline_steps=args.baseline_steps or budget.baseline_steps,
                                 **{field: getattr(args, field) for field in SARNN_FIELD_OVERRIDES
                                    if getattr(args, field) is not None})
    check_sarnn_overrides(budget)
    try:
        protocol_for(args.robot, args.demos_per_condition)  # refused before anything is recorded
    except ValueError as error:
        raise SystemExit(f"lerobot-hdpl reproduce: {error}") from None
    if args.validation_trials is not None and not 1 <= args.validation_trials <= VALIDATION_SEED_OFFSET:
        raise SystemExit(f"lerobot-hdpl reproduce: --validation-trials must be from 1 to {VALIDATION_SEED_OFFSET} "
                         f"(its seeds start {VALIDATION_SEED_OFFSET} above the table's), got {args.validation_trials}")
    try:
        squeeze_depth_m(args.squeeze_depth_mm)  # likewise
    except ValueError as error:
        raise SystemExit(f"lerobot-hdpl reproduce: {error}") from None
    try:
        reproduce(args.robot, budget, args.out, policies=args.policies, seed=args.seed,
                  eval_batch_size=args.eval_batch_size, quiet=args.quiet, jobs=args.jobs, learning_curve=args.learning_curve,
                  sarnn_overrides=sarnn_eval_overrides(args), demonstrations=demonstration_options(args),
                  train_seed=args.train_seed, validation_trials=args.validation_trials)
    except RecipeMismatch as err:
        print(f"lerobot-hdpl reproduce: {err}", file=sys.stderr)
        return 2
    return 0

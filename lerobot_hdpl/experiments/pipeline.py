"""Train and evaluate through LeRobot's own console scripts, resumably.

Every number the reproduction reports comes from the installed `lerobot-train` and
`lerobot-eval`, run as subprocesses exactly as a user would run them, so a count here equals
what `lerobot-eval` prints for the same checkpoint. The sim's outcome class of each episode
(success / force error / fall / fail), which LeRobot's eval loop does not carry, is written by
the env itself to a JSONL log (`--env.outcome_log`), and cross-checked against the success
flags of `eval_info.json`.
"""

from __future__ import annotations

import dataclasses
import json
import os
import shutil
import subprocess
import sys
from collections.abc import Sequence
from pathlib import Path

from lerobot_hdpl.experiments.tables import ConditionResult

DONE_MARKER = "hdpl_done.json"
"""Written into a run folder once its job finished, so a resumed reproduction skips it."""


def console_script(name: str) -> str:
    """Path of an installed console script of this interpreter's environment."""
    beside = Path(sys.executable).parent / name
    if beside.exists():
        return str(beside)
    found = shutil.which(name)
    if found is None:
        raise FileNotFoundError(f"console script '{name}' not found beside {sys.executable} or on PATH; is lerobot installed?")
    return found


PROGRESS_MARK = "step:"
"""lerobot-train's periodic log lines contain this; a run that shares the terminal echoes only them."""


def subprocess_threads(threads: int | None) -> int | None:
    """The OpenMP threads `run_logged(..., threads=threads)` gives its subprocess: `threads`, else this
    process's OMP_NUM_THREADS, else None (torch's default, the machine's cores)."""
    if threads is not None:
        return threads
    value = os.environ.get("OMP_NUM_THREADS", "")
    return int(value) if value.isdigit() else None


def run_logged(cmd: Sequence[str], log_path: Path, quiet: bool = False, echo_prefix: str | None = None,
               threads: int | None = None) -> None:
    """Run `cmd`, streaming its output to `log_path` and to the terminal (unless quiet).

    With `echo_prefix`, only lerobot-train's periodic log lines reach the terminal, prefixed: several
    runs can then share it without their progress bars overwriting each other. `threads` sets the
    subprocess's torch / OpenMP threads (two runs in parallel on two cores: one each).
    """
    log_path.parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ, PYTHONUNBUFFERED="1", HF_HUB_OFFLINE=os.environ.get("HF_HUB_OFFLINE", "1"))
    if threads is not None:
        env["OMP_NUM_THREADS"] = str(threads)
    with open(log_path, "w") as log:
        log.write(" ".join(cmd) + "\n")
        log.flush()
        process = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
        assert process.stdout is not None
        for line in process.stdout:
            log.write(line)
            log.flush()  # the log is where a --quiet run's progress is followed
            if quiet:
                continue
            if echo_prefix is None:
                sys.stdout.write(line)
            elif PROGRESS_MARK in line:
                sys.stdout.write(f"[{echo_prefix}] {line[line.index(PROGRESS_MARK):]}")
                sys.stdout.flush()
        code = process.wait()
    if code != 0:
        tail = "".join(log_path.read_text().splitlines(keepends=True)[-30:])
        raise RuntimeError(f"{Path(cmd[0]).name} failed with exit code {code}; log: {log_path}\n{tail}")


def train(
    policy_type: str,
    dataset_repo_id: str,
    dataset_root: Path,
    output_dir: Path,
    steps: int,
    batch_size: int,
    seed: int,
    extra_args: Sequence[str] = (),
    quiet: bool = False,
    echo_prefix: str | None = None,
    threads: int | None = None,
    keep_only_last: bool = False,
    recipe: dict[str, object] | None = None,
) -> Path:
    """Train one policy with `lerobot-train`; returns the final `pretrained_model` folder.

    A finished run (its done marker present) is not redone; an interrupted one resumes from
    its last checkpoint with `--resume=true`. `recipe` holds settings a run found in `output_dir`
    must have been trained with (see `recipe_mismatches`), `seed` among them; one trained otherwise
    raises `RecipeMismatch` rather than being reused. With `keep_only_last`, a finished run deletes its
    intermediate checkpoints.
    """
    pretrained = output_dir / "checkpoints" / "last" / "pretrained_model"
    if recipe and (pretrained / "train_config.json").exists():
        mismatches = recipe_mismatches(pretrained, {**recipe, "seed": seed})  # another seed is another run
        if mismatches:
            raise RecipeMismatch(
                f"{output_dir} holds a {policy_type} training with other settings: {'; '.join(mismatches)}. "
                f"It is neither reused nor continued: give these settings their own output folder "
                f"(reproduce --out), or delete {output_dir}"
            )
    if training_finished(output_dir, steps):
        if keep_only_last:
            prune_superseded_checkpoints(output_dir)
        return pretrained
    if pretrained.exists():
        # Interrupted, or finished with fewer steps than asked: continue it to `steps`. The resumed
        # run keeps its config, so a finished cosine schedule stays at its final learning rate.
        # The saved config names the folders it was trained in; a moved or copied run resumes into
        # its own folder, from its own dataset, instead of writing into the old ones.
        cmd = [console_script("lerobot-train"), f"--config_path={pretrained / 'train_config.json'}", "--resume=true",
               f"--steps={steps}", f"--output_dir={output_dir}", f"--dataset.root={dataset_root}"]
    else:
        if output_dir.exists():
            shutil.rmtree(output_dir)  # an attempt that died before its first checkpoint
        cmd = [
            console_script("lerobot-train"),
            f"--policy.type={policy_type}",
            f"--dataset.repo_id={dataset_repo_id}",
            f"--dataset.root={dataset_root}",
            f"--output_dir={output_dir}",
            f"--steps={steps}",
            f"--batch_size={batch_size}",
            f"--seed={seed}",
            f"--save_freq={max(1, steps // 4)}",
            "--policy.device=cpu",
            "--policy.push_to_hub=false",
            "--wandb.enable=false",
            # One decoding worker keeps up with the model (a batch of 8 episodes decodes in ~3 s,
            # a step takes ~10 s) and leaves the second core to the model.
            "--num_workers=1",
            *extra_args,
        ]
    log_name = "train_resume.log" if "--resume=true" in cmd else "train.log"
    run_logged(cmd, output_dir.parent / f"{output_dir.name}.{log_name}", quiet=quiet, echo_prefix=echo_prefix,
               threads=threads)
    (output_dir / DONE_MARKER).write_text(json.dumps({"policy": policy_type, "steps": steps, "seed": seed}))
    if keep_only_last:
        prune_superseded_checkpoints(output_dir)
    return pretrained


class RecipeMismatch(ValueError):
    """A run folder holds a training made with other settings than the ones asked for."""


def recipe_mismatches(pretrained: Path, recipe: dict[str, object]) -> list[str]:
    """One line per entry of `recipe` ("batch_size", "policy.<field>": value) that the run's saved
    lerobot-train config (`train_config.json`) holds with another value.

    `lerobot-train --resume=true` trains on with the saved config whatever flags come with it, so a
    run is only reused or continued when these agree.

    A policy field the saved config lacks was added after that run: it counts as the field's
    default, which every new field is given so as to keep the behaviour from before it.
    """
    saved = json.loads((pretrained / "train_config.json").read_text())
    found = []
    for key, asked in recipe.items():
        value = saved
        for part in key.split("."):
            value = value.get(part, _ABSENT) if isinstance(value, dict) else None
        if value is _ABSENT and key.startswith("policy."):
            value = _policy_field_default(saved.get("policy", {}).get("type"), key.removeprefix("policy."))
        if value != asked:
            found.append(f"{key} is {'absent' if value is _ABSENT else repr(value)}, asked {asked!r}")
    return found


_ABSENT = object()


def _policy_field_default(policy_type: str | None, name: str) -> object:
    """The default of field `name` of the registered policy config `policy_type` (_ABSENT: no such
    field, or no such type)."""
    from lerobot.configs import PreTrainedConfig

    if policy_type not in PreTrainedConfig.get_known_choices():
        return _ABSENT
    fields = {f.name: f for f in dataclasses.fields(PreTrainedConfig.get_choice_class(policy_type))}
    if name not in fields or fields[name].default is dataclasses.MISSING:
        return _ABSENT
    return fields[name].default


def training_finished(output_dir: Path, steps: int) -> bool:
    """A run in `output_dir` finished with at least `steps` optimizer steps (so it is not redone)."""
    marker = output_dir / DONE_MARKER
    if not marker.exists() or not (output_dir / "checkpoints" / "last" / "pretrained_model").exists():
        return False
    return json.loads(marker.read_text()).get("steps", steps) >= steps


def interrupted_at_step(output_dir: Path) -> int | None:
    """The step of the last save of a lerobot-train run in `output_dir` that never finished (no done
    marker), which a rerun resumes from; None for a finished run or one without a save."""
    last = output_dir / "checkpoints" / "last"
    if (output_dir / DONE_MARKER).exists() or not (last / "pretrained_model").exists():
        return None
    return int(last.resolve().name)


def checkpoint_id(checkpoint: Path) -> str:
    """Which save a `.../last/pretrained_model` path is now: results made from another are stale."""
    return str(checkpoint.resolve())


def prune_superseded_checkpoints(output_dir: Path) -> list[Path]:
    """Delete a finished run's intermediate checkpoints, keeping the one `last` points to.

    The intermediate saves exist so that an interrupted run can resume; once the run is done they
    are dead weight, and for the baselines a heavy one: model plus Adam state is ~620 MB per ACT
    save and ~490 MB per Diffusion save, four saves a run. Returns what was deleted.
    """
    checkpoints = output_dir / "checkpoints"
    last = (checkpoints / "last").resolve()
    superseded = [c for c in sorted(checkpoints.iterdir()) if c.name != "last" and c.resolve() != last]
    for checkpoint in superseded:
        shutil.rmtree(checkpoint)
    return superseded


def evaluate(
    checkpoint: Path,
    robot: str,
    policy_name: str,
    task: str,
    trials: int,
    seed: int,
    output_dir: Path,
    batch_size: int = 1,
    quiet: bool = False,
    policy_overrides: dict[str, object] | None = None,
) -> ConditionResult:
    """Evaluate a checkpoint with `lerobot-eval` on one condition; returns its outcomes.

    `policy_overrides` become `--policy.<field>=<value>` flags (inference settings such as
    `measured_input_weight`). A finished evaluation (its done marker present, of the same save and
    overrides) is read back instead of being redone.
    """
    outcome_log = output_dir / "outcomes.jsonl"
    overrides = flag_values(policy_overrides)
    if not evaluation_finished(output_dir, checkpoint, overrides, trials):
        if output_dir.exists():
            shutil.rmtree(output_dir)
        output_dir.mkdir(parents=True)
        cmd = [
            console_script("lerobot-eval"),
            f"--policy.path={checkpoint}",
            f"--env.type={robot}",
            f"--env.task={task}",
            f"--env.outcome_log={outcome_log}",
            f"--eval.n_episodes={trials}",
            f"--eval.batch_size={min(batch_size, trials)}",
            "--eval.use_async_envs=false",
            f"--seed={seed}",
            f"--output_dir={output_dir}",
            "--policy.device=cpu",
            *(f"--policy.{k}={v}" for k, v in overrides.items()),
        ]
        run_logged(cmd, output_dir / "eval.log", quiet=quiet)
        (output_dir / DONE_MARKER).write_text(json.dumps({"checkpoint": str(checkpoint), "task": task,
                                                          "checkpoint_id": checkpoint_id(checkpoint),
                                                          "policy_overrides": overrides, "trials": trials}))
    return read_outcomes(output_dir, robot, policy_name, task, trials)


def flag_values(settings: dict[str, object] | None) -> dict[str, str]:
    """Settings as the values of LeRobot's command-line flags (booleans lower case), as markers record them."""
    return {k: str(v).lower() if isinstance(v, bool) else str(v) for k, v in (settings or {}).items()}


def evaluation_finished(output_dir: Path, checkpoint: Path, policy_overrides: dict[str, str] | None = None,
                        trials: int | None = None) -> bool:
    """An evaluation in `output_dir` finished, of the save `checkpoint` is now (not an earlier one),
    with the same policy overrides (flag values as strings; none recorded: none given) and, when
    `trials` is given, that many trials (`reproduce --trials 50` after a 10-trial run redoes it)."""
    marker = output_dir / DONE_MARKER
    if not marker.exists():
        return False
    record = json.loads(marker.read_text())
    if record.get("policy_overrides", {}) != (policy_overrides or {}):
        return False
    # A marker written before trial counts were recorded is judged by its outcome log.
    if trials is not None and record.get("trials", len(evaluated_trials(output_dir))) != trials:
        return False
    return made_from(marker, record.get("checkpoint_id"), checkpoint)


SAVE_PATH_PARTS = 4
"""A save is told apart by the last parts of its path: <policy>/checkpoints/<step>/pretrained_model."""


def made_from(record: Path, recorded_id: str | None, checkpoint: Path) -> bool:
    """`record` (an evaluation marker, a latency profile, a figure) came from the save `checkpoint` is now.

    Saves compare by their place in the run folder, not by absolute path, so that a copied or moved
    output folder (`cp -r outputs/reproduce outputs/reproduce_trials50`) keeps what it holds.
    Records written before ids were kept carry none: they count as current if written after the save.
    """
    if recorded_id is not None:
        return Path(recorded_id).parts[-SAVE_PATH_PARTS:] == Path(checkpoint_id(checkpoint)).parts[-SAVE_PATH_PARTS:]
    return record.stat().st_mtime >= checkpoint.resolve().stat().st_mtime


def evaluated_trials(output_dir: Path) -> list[dict]:
    """The evaluated trials in `output_dir`'s outcome log (none without one), in seed order.

    lerobot-eval resets every rollout with an explicit seed; a vector env that finished early
    auto-resets without one and keeps stepping until its batch is done. Only the first finished
    episode of each explicit seed is an evaluated trial.
    """
    log = output_dir / "outcomes.jsonl"
    if not log.exists():
        return []
    by_seed: dict[int, dict] = {}
    for line in log.read_text().splitlines():
        record = json.loads(line) if line.strip() else {}
        if record.get("seed") is not None:
            by_seed.setdefault(int(record["seed"]), record)
    return [by_seed[s] for s in sorted(by_seed)]


def read_outcomes(output_dir: Path, robot: str, policy_name: str, task: str, trials: int) -> ConditionResult:
    """Join the env's outcome log with lerobot-eval's eval_info.json and check they agree."""
    records = evaluated_trials(output_dir)
    if len(records) != trials:
        raise RuntimeError(f"{output_dir}: the env logged {len(records)} finished episodes, expected {trials}")
    overall = json.loads((output_dir / "eval_info.json").read_text())["overall"]
    lerobot_successes = round(overall["pc_success"] * overall["n_episodes"] / 100)
    result = ConditionResult(robot, policy_name, task,
                             outcomes=[r["outcome"] for r in records],
                             both_reached=[bool(r.get("both_reached", False)) for r in records],
                             lifted=[bool(r.get("lifted", False)) for r in records],
                             positions=[r["condition"]["position_index"] for r in records if "condition" in r])
    ours = result.counts()["success"]
    if ours != lerobot_successes:
        raise RuntimeError(f"{output_dir}: outcome log has {ours} successes but lerobot-eval counted {lerobot_successes}")
    return result


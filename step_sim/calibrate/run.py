"""Run a calibration plan on a backend and turn the trials into the table, trials and report.

Trials run in ``workers`` processes (``step_sim.parallel``; or Ray tasks with ``ray``),
grouped so that a worker meets equal boxes in a row and reuses their compiled cells;
results come back in that (sorted plan) order whatever the backend, so the table does not
depend on it. The table (:mod:`step_sim.control.cost_table`), the trials (``*_trials.json``,
a missing measurement as ``null``) and the markdown report (:mod:`.report`) are written
side by side through ``step_sim.files`` (atomic writes).
"""

from __future__ import annotations

import datetime
import json
import subprocess
import time
from pathlib import Path

from step_sim.calibrate.plan import (
    DEFAULT_LEVELS,
    DEFAULT_LOW_TRIALS,
    check_plan,
    plan_trials,
    quick_plan,
)
from step_sim.calibrate.trial import run_trial
from step_sim.files import nan_to_none, read_json, write_json, write_text

TASK = "pack_buffer1"
"""The one-box cell every trial runs on."""


def calibrate(
    trials: int,
    seed: int,
    workers: int = 2,
    levels=DEFAULT_LEVELS,
    log=print,
    ray=None,
    low_trials: int = DEFAULT_LOW_TRIALS,
    quick: bool = False,
    checkpoint: Path | None = None,
    resume: bool = False,
):
    """Run the plan (``quick``: :func:`~step_sim.calibrate.plan.quick_plan`) -> (table
    dict, trial results, wall seconds). ``checkpoint``: append each finished trial there
    (:mod:`.checkpoint`; not for ``quick``); ``resume``: run only the trials it lacks."""
    from step_sim.calibrate import checkpoint as ckpt
    from step_sim.control.cost_table import build_table
    from step_sim.errors import ConfigError
    from step_sim.parallel import make_runner, with_progress

    if quick:
        plan, levels, low_trials = quick_plan(seed), (0,), 0
    else:
        plan = plan_trials(trials, seed, check_plan(trials, levels, low_trials), low_trials)
    # group equal boxes on one worker so each reuses its compiled cell
    plan.sort(key=lambda t: (t["dims"], t["category"], t["face"], t["level"]))
    # the code the trials run is the checkout's now (workers import it on their first
    # trial); a commit made while a long run goes on must not be credited with it
    code_commit = checkout_commit()
    finished: dict[str, dict] = {}
    writer = None
    if checkpoint is not None and not quick:
        if resume:
            if code_commit.endswith("-dirty"):
                raise ConfigError(
                    f"cannot resume on a checkout with uncommitted changes ({code_commit}): "
                    "the checkpoint's trials could not be matched to the code they ran"
                )
            finished = ckpt.load(checkpoint, code_commit, plan)
        elif Path(checkpoint).exists():
            raise ConfigError(
                f"a calibration checkpoint exists at {str(checkpoint)!r}: pass --resume to "
                "go on from it, or delete it to start afresh"
            )
        writer = ckpt.Writer(checkpoint, code_commit, plan, resume)
    todo = [t for t in plan if ckpt.trial_key(t) not in finished]
    if finished:
        log(f"  resuming: {len(finished)} of {len(plan)} trials from {checkpoint}")
    t0 = time.time()
    done = 0

    def progress(i, res):
        nonlocal done
        done += 1
        if writer is not None:
            writer.add(todo[i], res)
        if done % 10 == 0 or done == len(todo):
            log(f"  {done}/{len(todo)} trials, {time.time() - t0:.0f} s")

    # fork: each worker imports mujoco once and reuses its compiled cells across trials
    bar = with_progress(len(todo), "calibration trials", progress)
    try:
        fresh = iter(make_runner(workers, ray, start="fork").map(run_trial, todo, bar))
    finally:
        bar.bar.close()
    results = [finished.get(ckpt.trial_key(t)) or next(fresh) for t in plan]
    wall = time.time() - t0
    source = {
        "seed": seed,
        "trials": len(plan) if quick else trials,
        "levels": list(levels),
        "low_trials": low_trials,
        "n_trials": len(results),
        "resumed_trials": len(finished),
        "cell_m": 0.08,
        "task": TASK,
        "wall_s": round(wall, 1),
        # per trial, model build included (machine and load dependent: for budgets)
        "trial_wall_s": round(sum(r["wall_s"] for r in results) / max(1, len(results)), 2),
        "workers": workers,
        "commit": code_commit,
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
    if quick:
        source["quick"] = True
    return build_table(results, source, complete=not quick), results, wall


def _git(*args: str) -> str:
    return subprocess.run(["git", *args], capture_output=True, text=True, check=True).stdout


def checkout_commit() -> str:
    """The checkout's short commit, ``-dirty`` when tracked files differ from it (the
    trials then ran code no commit holds)."""
    try:
        head = _git("rev-parse", "--short", "HEAD").strip()
        dirty = _git("status", "--porcelain", "--untracked-files=no").strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head + ("-dirty" if dirty else "")


def rebuild(trials_path: Path, out: Path) -> tuple[Path, Path, Path]:
    """Re-aggregate saved trials (``*_trials.json``) into table + report, no physics."""
    from step_sim.control.cost_table import build_table

    old = read_json(out, "cost table") if Path(out).is_file() else {}
    results = read_json(trials_path, "calibration trials")
    source = old.get("source", {"rebuilt_from": str(trials_path)})
    return write_outputs(build_table(results, source, not source.get("quick")), results, out)


def write_outputs(table: dict, results: list[dict], out: Path) -> tuple[Path, Path, Path]:
    """Write the table JSON, the trials JSON and the markdown report next to each other."""
    from step_sim.calibrate.report import report_markdown
    from step_sim.control.cost_table import write_table

    out = Path(out)
    write_table(out, table)
    trials_path = out.with_name(out.stem + "_trials.json")
    dump = nan_to_none(json.loads(json.dumps(results, default=str)))  # NaN: not measured
    write_json(trials_path, dump, indent=1)
    report = write_text(out.with_name(out.stem + "_report.md"), report_markdown(table, results))
    return out, trials_path, report

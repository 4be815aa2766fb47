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
import hashlib
import json
import os
import subprocess
import time
from pathlib import Path

from step_sim.bins import PAPER_BIN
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
    overwrite: bool = False,
    seal_scale: float = 1.0,
    bin_name: str = PAPER_BIN,
):
    """Run the plan (``quick``: :func:`~step_sim.calibrate.plan.quick_plan`) -> (table
    dict, trial results, wall seconds). ``checkpoint``: append each finished trial there
    (:mod:`.checkpoint`); ``resume``: run only the trials it lacks; ``overwrite``: discard
    a checkpoint found there (else a run that does not resume it is refused).
    ``seal_scale``: every trial's cell grips with ``SealModel.scaled(seal_scale)`` (the
    seal sensitivity study; range-checked before any trial runs); other than 1 it is a
    key of each planned trial (so of the checkpoint's plan and the trials file) and of
    the table's ``source``. ``bin_name``: the packing bin whose floor the targets lie on
    and whose cell the trials run in (``plan.plan_trials``; the paper's: the shipped
    tables)."""
    from step_sim.calibrate import checkpoint as ckpt
    from step_sim.control.cost_table import build_table
    from step_sim.errors import ConfigError
    from step_sim.parallel import make_runner, with_progress
    from step_sim.sim.gripper import check_seal_scale

    seal_scale = check_seal_scale(seal_scale)
    if quick:
        plan, levels, low_trials = quick_plan(seed, bin_name), (0,), 0
    else:
        levels = check_plan(trials, levels, low_trials)
        plan = plan_trials(trials, seed, levels, low_trials, bin_name)
    plan = with_seal_scale(plan, seal_scale)
    # group equal boxes on one worker so each reuses its compiled cell
    plan.sort(key=lambda t: (t["dims"], t["category"], t["face"], t["level"]))
    # the code the trials run is the checkout's now (workers import it on their first
    # trial); a commit made while a long run goes on must not be credited with it
    code_commit = checkout_commit()
    finished: dict[str, dict] = {}
    writer = None
    if resume and overwrite:
        raise ConfigError("--resume goes on from the checkpoint, --overwrite discards it: pick one")
    if checkpoint is not None:
        if resume:
            if code_commit.endswith("-dirty"):
                raise ConfigError(
                    f"cannot resume on a checkout with uncommitted changes ({code_commit}): "
                    "the checkpoint's trials could not be matched to the code they ran"
                )
            finished = ckpt.load(checkpoint, code_commit, plan)
        elif Path(checkpoint).exists() and not overwrite:
            head = ckpt.read_header(checkpoint)
            same = head is not None and head.get("plan") == ckpt.plan_hash(plan)
            raise ConfigError(
                f"a calibration checkpoint exists at {str(checkpoint)!r}"
                + (
                    ": pass --resume to go on from it"
                    if same
                    else " for another plan (--quick, --trials, --seed, --levels, "
                    "--low-trials, --seal-scale or --bin differ): rerun its arguments with --resume"
                )
                + ", or --overwrite to discard it and start afresh"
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
    if seal_scale != 1.0:
        source["seal_scale"] = seal_scale
    if bin_name != PAPER_BIN:
        source["bin"] = bin_name
    if quick:
        source["quick"] = True
    return build_table(results, source, complete=not quick), results, wall


def with_seal_scale(plan: list[dict], seal_scale: float) -> list[dict]:
    """``plan`` with every trial's ``seal_scale`` key set (``trial.trial_seal_scale``);
    at the shipped seal (1.0) the plan as it is, so its trials and hash are unchanged."""
    if float(seal_scale) == 1.0:
        return plan
    return [{**t, "seal_scale": float(seal_scale)} for t in plan]


PACKAGE_ROOT = Path(__file__).resolve().parents[2]
"""The folder that holds the ``step_sim`` package: the project's checkout when it runs
from one (an editable install), else an installation folder."""


def _git(root: Path, *args: str) -> str:
    """``git`` in ``root`` with the repository's command hooks off (``core.fsmonitor``
    would run a configured command on ``status``) and no locks taken."""
    cmd = ["git", "-C", str(root), "-c", "core.fsmonitor=false", "-c", "core.hooksPath=/dev/null",
           *args]  # fmt: skip
    env = {**os.environ, "GIT_OPTIONAL_LOCKS": "0", "GIT_TERMINAL_PROMPT": "0"}
    for key in ("GIT_DIR", "GIT_WORK_TREE", "GIT_INDEX_FILE"):  # the package's own, only
        env.pop(key, None)
    done = subprocess.run(cmd, capture_output=True, text=True, check=True, env=env, timeout=30)
    return done.stdout


def source_hash(root: Path | None = None) -> str:
    """First 12 hex digits of the SHA-256 over the package's ``*.py`` files (path and
    bytes, sorted): the code's identity where no checkout records it."""
    pkg = (root or PACKAGE_ROOT) / "step_sim"
    h = hashlib.sha256()
    for p in sorted(pkg.rglob("*.py")):
        h.update(str(p.relative_to(pkg)).encode() + b"\0" + p.read_bytes() + b"\0")
    return h.hexdigest()[:12]


def checkout_commit(root: Path | None = None) -> str:
    """The short commit of the checkout the package runs from (``root``, default
    :data:`PACKAGE_ROOT`; never the current folder), ``-dirty`` when tracked files differ
    from it (the trials then ran code no commit holds). A package outside any checkout of
    its own (installed, or inside another repository) is ``source-<hash>`` of its files
    (:func:`source_hash`), so a resume still compares the code."""
    root = Path(root or PACKAGE_ROOT)
    try:
        top = Path(_git(root, "rev-parse", "--show-toplevel").strip()).resolve()
        if top != root.resolve():
            raise LookupError(f"{root} is inside the repository {top}, not its checkout")
        head = _git(root, "rev-parse", "--short", "HEAD").strip()
        dirty = _git(root, "status", "--porcelain", "--untracked-files=no").strip()
    except (OSError, LookupError, subprocess.SubprocessError):
        return f"source-{source_hash(root)}"
    return head + ("-dirty" if dirty else "")


def rebuild(trials_path: Path, out: Path) -> tuple[Path, Path, Path]:
    """Re-aggregate saved trials (``*_trials.json``) into table + report, no physics."""
    from step_sim.control.cost_table import build_table

    old = read_json(out, "cost table") if Path(out).is_file() else {}
    results = read_json(trials_path, "calibration trials")
    source = old.get("source", {"rebuilt_from": str(trials_path)})
    return write_outputs(build_table(results, source, not source.get("quick")), results, out)


def run_plan(plan: list[dict], fn, what: str, workers: int = 2, ray=None, log=print):
    """Run ``fn`` on every trial of ``plan`` (sorted by the caller so that equal boxes
    meet one worker in a row) on a backend, with a progress bar -> (results in plan order,
    wall seconds, the checkout commit the runs execute)."""
    from step_sim.parallel import make_runner, with_progress

    commit = checkout_commit()  # the code the runs execute (workers import it on their first run)
    t0 = time.time()
    bar = with_progress(len(plan), what, lambda i, r: None)
    try:
        results = list(make_runner(workers, ray, start="fork").map(fn, plan, bar))
    finally:
        bar.bar.close()
    wall = time.time() - t0
    log(f"  {len(results)} {what} in {wall:.0f} s")
    return results, wall, commit


def write_term_outputs(
    table: dict, runs: list[dict], out: Path, name: str, report: str
) -> tuple[Path, Path, Path]:
    """Write ``table`` (with an added term's block) to ``out``, the term's runs beside it
    (``<stem>_<name>_trials.json``) and its markdown ``report`` (``<stem>_<name>_report.md``)."""
    from step_sim.control.cost_table import write_table

    out = Path(out)
    write_table(out, table)
    path = out.with_name(f"{out.stem}_{name}_trials.json")
    write_json(path, nan_to_none([{**r, "dims": list(r["dims"])} for r in runs]), indent=1)
    return out, path, write_text(out.with_name(f"{out.stem}_{name}_report.md"), report)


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

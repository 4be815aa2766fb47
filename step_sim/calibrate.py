"""Calibrate the time-cost table from physics: seeded pick-and-place trials in the cell.

Each trial executes one action on the ``pack_buffer1`` cell (one box on the conveyor):
a box drawn like the packing item stream (dims uniform 1..5 cells), every face of it in
the tested surface category, picked by the tested face at the tested starting speed
level and placed at a random free-floor position of the 10 x 10 grid. For each face x
face ``trials`` boxes are drawn and each is run in every category at every starting
level (paired),
in parallel worker processes. Besides, for each side face, ``trials`` *low* boxes (one cell
high, so that face is one cell high on the conveyor; l and w drawn the same way) run in
every category at :data:`LOW_LEVEL` only (``"size_class": "low"``, their own seeded
stream, so the main plan is unchanged); they feed the table's ``low_box_faces`` block. Results go through :mod:`step_sim.control.cost_table` into the
``step-sim.costs/1`` table the packing ``table`` cost model reads, plus a markdown report
beside the paper's real-cell figures.
"""

from __future__ import annotations

import datetime
import itertools
import json
import multiprocessing as mp
import subprocess
import time
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError
from step_sim.files import nan_to_none, write_json, write_text
from step_sim.workers import die_with_parent

FACES = ("top", "front", "back", "left", "right")
CATEGORIES = (0, 1, 2)
DEFAULT_LEVELS = (0, 2, 4)
GRID = (10, 10, 10)
LOW_FACES = ("front", "back", "left", "right")
LOW_LEVEL = 4
"""Starting level of the low-box trials: the slowest default level, so what fails there is
mostly the grasp geometry, not the seal."""
# Paper, "Real World Experiments": transport 3 s smooth / 6 s taped-plastic / 10 s labeled;
# reorientation +6 s front, +12 s side; back infeasible, assigned 100 s.
PAPER_TRANSPORT = {0: 3.0, 1: 6.0, 2: 10.0}
PAPER_REORIENT = {"top": 0.0, "front": 6.0, "left": 12.0, "right": 12.0}
PAPER_BACK = 100.0


def plan_trials(trials: int, seed: int, levels=DEFAULT_LEVELS) -> list[dict]:
    """The seeded trial list: one dict per trial (face, category, level, dims, position)."""
    if trials < 1:
        raise ConfigError(f"--trials must be >= 1, got {trials}")
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])

    out = []
    for face in FACES:
        for _ in range(trials):
            dims = tuple(int(d) for d in rng.integers(1, 6, size=3))
            pos = _floor_position(rng, face, dims)
            # paired design: the same box and target in every category and at every
            # starting level, so categories and levels are compared on equal boxes
            for cat, level in itertools.product(CATEGORIES, levels):
                out.append(_trial(face, cat, level, dims, pos))
    return out + plan_low_trials(trials, seed)


def _trial(face: str, category: str, level: int, dims, position, **extra) -> dict:
    """One planned trial (the keys, in this order, are what the plan's hash covers)."""
    return {"face": face, "category": category, "level": int(level), "dims": dims,
            "position": position, **extra}  # fmt: skip


def _floor_position(rng: np.random.Generator, face: str, dims) -> list[int]:
    """A random grid position on the bin floor where the box, placed by ``face``, fits."""
    from step_sim.control.grasp import place_rotation

    size = np.abs(place_rotation(face)) @ np.array(dims, float)
    return [int(rng.integers(0, GRID[a] - int(size[a]) + 1)) for a in range(2)] + [0]


def plan_low_trials(trials: int, seed: int, level: int = LOW_LEVEL) -> list[dict]:
    """Per side face ``trials`` boxes one cell high (h = 1), every category."""

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
    out = []
    for face in LOW_FACES:
        for _ in range(trials):
            dims = (*(int(d) for d in rng.integers(1, 6, size=2)), 1)
            pos = _floor_position(rng, face, dims)
            for cat in CATEGORIES:
                out.append(_trial(face, cat, level, dims, pos, size_class="low"))
    return out


_ENVS: dict = {}


def _env_for(dims, category: int):
    from step_sim import sim

    key = (dims, category)
    if key not in _ENVS:
        spec = sim.BoxSpec(0, dims, dict.fromkeys(sim.FACES, category))
        _ENVS[key] = sim.load("pack_buffer1", 0, specs=[spec])
    return _ENVS[key]


def run_trial(trial: dict) -> dict:
    """Execute one trial in a fresh episode of its cell; returns the trial plus results."""
    from step_sim.bridge import placement_target
    from step_sim.control.executor import Executor, PlaceTarget
    from step_sim.control.grasp import place_rotation
    from step_sim.control.physics_cell import task_cell

    env = _env_for(tuple(trial["dims"]), int(trial["category"]))
    env.reset()
    task = env.task
    cell = task_cell(env)
    size = (np.abs(place_rotation(trial["face"])) @ np.array(trial["dims"], float)).astype(int)
    placement = {
        "face": trial["face"],
        "rotated": False,
        "position": trial["position"],
        "size": size.tolist(),
    }
    centre, R, wall = placement_target(task, placement, trial["dims"])
    ex = Executor(cell)
    t0 = time.time()
    m = ex.execute(0, 0, trial["face"], PlaceTarget(centre, R, wall), start_level=trial["level"])
    return {
        **trial,
        "total_s": m.total_s,
        "transport_s": m.transport_s,
        "reorient_s": m.reorient_s,
        "retry_s": m.retry_s,
        "retries": m.retries,
        "placed": bool(m.released),
        "outcome": m.outcome.value,
        "status": m.status,
        "failures": list(ex.failures),
        "wall_s": time.time() - t0,
    }


def calibrate(trials: int, seed: int, workers: int = 2, levels=DEFAULT_LEVELS, log=print):
    """Run all trials (``workers`` processes) -> (table dict, trial results, wall seconds)."""
    from step_sim.control.cost_table import build_table

    plan = plan_trials(trials, seed, levels)
    # group equal boxes on one worker so each reuses its compiled cell
    plan.sort(key=lambda t: (t["dims"], t["category"]))
    t0 = time.time()
    results = []
    ctx = mp.get_context("fork")
    with ctx.Pool(workers, initializer=die_with_parent) as pool:
        for k, res in enumerate(pool.imap(run_trial, plan, chunksize=2), 1):
            results.append(res)
            if k % 10 == 0 or k == len(plan):
                log(f"  {k}/{len(plan)} trials, {time.time() - t0:.0f} s")
    wall = time.time() - t0
    source = {
        "seed": seed,
        "trials": trials,
        "levels": list(levels),
        "n_trials": len(results),
        "cell_m": 0.08,
        "task": "pack_buffer1",
        "wall_s": round(wall, 1),
        "workers": workers,
        "commit": _commit(),
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
    }
    return build_table(results, source), results, wall


def _commit() -> str:
    try:
        return subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _paper_total(face: str, cat: int) -> float:
    if face == "back":
        return PAPER_BACK
    return PAPER_REORIENT[face] + PAPER_TRANSPORT[cat]


def report_markdown(table: dict, results: list[dict]) -> str:
    """Markdown report: the calibrated table beside the paper's real-cell figures."""
    lines = [
        "# Calibrated time costs vs the paper's real cell",
        "",
        f"Source: {json.dumps(table['source'])}",
        "",
        "Per face and surface category (0 smooth, 1 taped/plastic, 2 labeled): our expected "
        "action time at the fastest-on-average starting level (retries included; a trial the "
        "cell could not finish counts its burned time plus the slowest action the cell "
        "completed (fallback), its parts over the placed trials, the share placed, and the "
        "paper's figure (reorientation + transport; back = the 100 s penalty).",
        "",
        "| face | cat | level | mean s | std | fail rate | retries | reorient s | transport s |"
        " placed | paper s |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    main = [r for r in results if r.get("size_class") is None]
    for face in FACES:
        for cat in CATEGORIES:
            e = table["faces"][face][str(cat)]
            sel = [
                r
                for r in main
                if r["face"] == face
                and r["category"] == cat
                and r["level"] == int(e["speed_level"])
            ]
            ro = np.mean([r["reorient_s"] for r in sel]) if sel else float("nan")
            tr = np.mean([r["transport_s"] for r in sel if r["placed"]] or [float("nan")])
            lines.append(
                f"| {face} | {cat} | {int(e['speed_level'])} | {e['mean']:.2f} | {e['std']:.2f} | "
                f"{e['fail_rate']:.2f} | {e['retries']:.2f} | {ro:.2f} | {tr:.2f} | "
                f"{e['placed_rate']:.2f} | {_paper_total(face, cat):.0f} |"
            )
    lines += ["", "## First-attempt failure rate by starting level", ""]
    levels = sorted({r["level"] for r in main})
    lines.append("| face | cat | " + " | ".join(f"L{lv}" for lv in levels) + " |")
    lines.append("|---|---|" + "---|" * len(levels))
    for face in FACES:
        for cat in CATEGORIES:
            row = table["faces"][face][str(cat)]["levels"]
            cells = [
                f"{row[str(lv)]['fail_rate']:.2f} ({row[str(lv)]['mean']:.1f} s)"
                if str(lv) in row
                else "-"
                for lv in levels
            ]
            lines.append(f"| {face} | {cat} | " + " | ".join(cells) + " |")
    lines += _low_section(table, results)
    lines += _differences(table, main)
    reasons: dict[str, int] = {}
    for r in results:
        for f in r["failures"]:
            key = f.split(" at level")[0].split(" (")[0]
            reasons[key] = reasons.get(key, 0) + 1
    lines += ["", "## Failure reasons (all attempts)", ""]
    lines += [f"- {k}: {v}" for k, v in sorted(reasons.items(), key=lambda kv: -kv[1])]
    return "\n".join(lines) + "\n"


def _low_section(table: dict, results: list[dict]) -> list[str]:
    """Side faces of low boxes (one cell high): their own trials and table entries."""
    low = table.get("low_box_faces")
    if not low:
        return []
    lines = [
        "",
        f"## Side faces of boxes <= {low['max_h_cells']} cell high, level {LOW_LEVEL} trials",
        "",
        "Boxes one cell (76 mm) high on the conveyor, so every side face is one cell high; "
        "the table's `low_box_faces` block prices such faces with these means instead of "
        "the face's own row.",
        "",
        "| face | cat | mean s | placed | n | not graspable | face row mean s |",
        "|---|---|---|---|---|---|---|",
    ]
    for face in LOW_FACES:
        for cat in CATEGORIES:
            e = low["faces"].get(face, {}).get(str(cat))
            if e is None:
                continue
            sel = [
                r
                for r in results
                if r.get("size_class") == "low" and r["face"] == face and r["category"] == cat
            ]
            ng = sum(1 for r in sel if _outcome(r) == "not_graspable")
            lines.append(
                f"| {face} | {cat} | {e['mean']:.2f} | {e['placed_rate']:.2f} | {e['n']} | "
                f"{ng} | {table['faces'][face][str(cat)]['mean']:.2f} |"
            )
    return lines


def _outcome(trial: dict):
    """A trial's typed outcome (trials saved before the enum: read from their status)."""
    from step_sim.control.outcome import legacy_outcome, parse_outcome

    if "outcome" in trial:
        return parse_outcome(trial["outcome"])
    return legacy_outcome(trial["status"])


def rebuild(trials_path: Path, out: Path) -> tuple[Path, Path, Path]:
    """Re-aggregate saved trials (``*_trials.json``) into table + report, no physics."""
    from step_sim.control.cost_table import build_table

    old = json.loads(Path(out).read_text()) if Path(out).is_file() else {}
    results = json.loads(Path(trials_path).read_text())
    table = build_table(results, old.get("source", {"rebuilt_from": str(trials_path)}))
    return write_outputs(table, results, out)


def _differences(table: dict, results: list[dict]) -> list[str]:
    """The large differences to the paper's cell, with their measured figures and why."""
    f = table["faces"]

    def placed_mean(face, key, cat=None):
        """Mean over placed trials at the table's chosen level (all categories if None)."""
        v = [
            r[key]
            for r in results
            if r["face"] == face
            and r["placed"]
            and (cat is None or r["category"] == cat)
            and r["level"] == int(f[face][str(r["category"])]["speed_level"])
        ]
        return float(np.mean(v)) if v else float("nan")

    def l0_fail(face, cat):
        row = f[face][str(cat)]["levels"].get("0")
        return row["fail_rate"] if row else float("nan")

    ro_front, ro_side = (
        placed_mean("front", "reorient_s"),
        np.nanmean([placed_mean("left", "reorient_s"), placed_mean("right", "reorient_s")]),
    )
    return [
        "",
        "## Large differences to the paper and why",
        "",
        f"- **Smooth transport** ({placed_mean('top', 'transport_s', 0):.1f} s measured vs 3 s): "
        "close. Our action time adds the approach from home and the vacuum dwell "
        f"(top/smooth total {f['top']['0']['mean']:.1f} s); the paper times them separately.",
        f"- **Taped / labeled**: the paper fixed slower trajectories (6 s / 10 s) after 8 of 10 "
        f"failures at 3 s on tape. Here first attempts at the fastest level fail "
        f"{100 * l0_fail('top', 1):.0f} % (taped) and {100 * l0_fail('top', 2):.0f} % (labeled) "
        "of top-face trials; the failures are mass dependent (fixed seal force against "
        "m (g + a)), so light boxes hold at every level and heavy ones need the slow end of the "
        "ladder; the table's mean includes the retries down the ladder.",
        f"- **Reorientation** (front {ro_front:.1f} s, sides {ro_side:.1f} s measured vs +6 s / "
        "+12 s): our wrist turn is one timed joint segment at the arm's speed limits while the "
        "box is carried out of the conveyor; the paper's cell used conservative fixed-duration "
        "reorientation motions. When a face needs the staging regrasp its detour is added here "
        "(several seconds).",
        f"- **Back face** (expected {f['back']['0']['mean']:.1f} s, placed "
        f"{100 * f['back']['0']['placed_rate']:.0f} % vs infeasible/100 s): in this cell the "
        "conveyor stands behind the base and the staging table lets the arm turn the box, so "
        "some back faces are reachable; where neither works the trial counts its burned time "
        "plus the slowest completed action (no 100 s constant is used).",
        "- **Side faces on small boxes** fail often: the 210 x 130 mm plate does not fit a "
        "1-cell (8 cm) face, cups off the face do not seal, and the plate collides with the "
        "conveyor or the staging table; that is kinematics and the seal model, so the table "
        "prices the side faces of one-cell-high boxes from their own trials (`low_box_faces`, "
        "section above).",
        "- **Bin positions** next to the wall facing the robot are partly unreachable (the "
        "forearm meets the wall), which lowers every face's placed rate.",
    ]


def write_outputs(table: dict, results: list[dict], out: Path) -> tuple[Path, Path, Path]:
    """Write the table JSON, the trials JSON and the markdown report next to each other."""
    from step_sim.control.cost_table import write_table

    out = Path(out)
    write_table(out, table)
    trials_path = out.with_name(out.stem + "_trials.json")
    dump = nan_to_none(json.loads(json.dumps(results, default=str)))  # NaN: not measured
    write_json(trials_path, dump, indent=1)
    report = write_text(out.with_name(out.stem + "_report.md"), report_markdown(table, results))
    return out, trials_path, report

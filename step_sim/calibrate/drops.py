"""The drop-rate curve: how often a carry at a forced speed level loses its box.

The main calibration runs every trial with the load rule on (``ExecutorConfig.load_speed``:
the executor carries a grasp at the fastest level its analytic seal load allows), so its
trials measure refusals and times, not drops: the rule steers clear of the levels that
would drop a box. The drop trials switch the rule off and force the level. For each mass
class ``carries`` boxes are drawn from the item stream restricted to that class (as the
main plan draws them), each with its own free-floor target; every box is carried by its
top face from level 0 to the bottom of the ladder in every surface category (paired:
levels and surfaces are compared on equal boxes). A trial is one attempt
(``retry_limit`` 1): the box is either carried (its first attempt left the belt: placed,
off target, tipped, or lost in the air) or not (a planning outcome: no grasp, no seal, a
grip too weak for even the slowest level, which the pick planner never tries). The drop
rate of a (surface, mass class, level) cell is lost / carried with its Wilson interval.
The grasp monitor's speed override after a slip onset stays on: it is part of the cell.

The curve is the table's ``drops`` block (``calibrate --drops-for TABLE``) and its report
(``<stem>_drops_report.md``), which sets each level's mean transport time beside its drop
rate: the paper's cell lost 8 of 10 taped boxes at a 3 s transport.
"""

from __future__ import annotations

import time

import numpy as np

from step_sim.cartons import SURFACES
from step_sim.control.speed import SPEED_LADDER

DROP_FACE = "top"
"""The face every drop trial grips (the seal of the other faces differs by their cups,
which the main plan's face rows price; the curve isolates speed x surface x mass)."""
DROP_SEED_CHILD = 4
"""Child of ``SeedSequence(seed)`` the drop plan draws from (0..3 are the main plan's,
the low boxes', the quick plan's and the fidelity study's)."""
SURFACE_NAMES = SURFACES
"""Surface categories by index (``step_sim.cartons.SURFACES``)."""


def drop_plan(carries: int, seed: int, seal_scale: float = 1.0) -> list[dict]:
    """The seeded drop trials: per mass class ``carries`` boxes, each at every level of
    the speed ladder in every surface category (54 trials per box triple of classes).
    ``seal_scale``: the cell's seal, ``SealModel.scaled(seal_scale)`` (range-checked; other
    than 1 a key of every trial, ``calibrate.run.with_seal_scale``)."""
    from step_sim.calibrate.plan import CATEGORIES, floor_position, planned_trial
    from step_sim.calibrate.run import with_seal_scale
    from step_sim.cartons import MASS_CLASSES, draw_dims_in_class
    from step_sim.errors import ConfigError
    from step_sim.sim.gripper import check_seal_scale

    if isinstance(carries, bool) or not isinstance(carries, int) or carries < 1:
        raise ConfigError(f"drop carries {carries!r} must be an integer >= 1")
    seal_scale = check_seal_scale(seal_scale)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(DROP_SEED_CHILD + 1)[-1])
    out = []
    for cls in MASS_CLASSES:
        for b in range(carries):
            dims = draw_dims_in_class(rng, cls)
            pos = floor_position(rng, DROP_FACE, dims)
            for cat in CATEGORIES:
                for lv in SPEED_LADDER:
                    out.append(planned_trial(DROP_FACE, cat, lv.index, dims, pos, box=b))
    return with_seal_scale(out, seal_scale)


def run_drop_trial(trial: dict) -> dict:
    """One forced-level carry (load rule off, one attempt) in a fresh episode of its cell
    (its gripper at the trial's ``seal_scale``, ``trial.trial_seal_scale``)."""
    from step_sim.calibrate.trial import env_for, execute_trial, trial_seal_scale
    from step_sim.control.executor_config import ExecutorConfig
    from step_sim.control.outcome import Outcome

    t0 = time.time()
    config = ExecutorConfig(retreat=False, load_speed=False, retry_limit=1)
    env = env_for(trial["dims"], trial["category"], trial_seal_scale(trial))
    m, _ = execute_trial(env, trial, config=config)
    return {
        **trial,
        "outcome": m.outcome.value,
        "carried": not m.outcome.planning,
        "dropped": m.outcome is Outcome.SUCTION_LOST,
        "transport_s": float(m.transport_s) if m.released else None,
        "total_s": float(m.total_s),
        "slowed": bool(m.slowed),
        "wall_s": time.time() - t0,
    }


def drop_block(results: list[dict], carries: int, seed: int, wall_s: float) -> dict:
    """The table's ``drops`` block: per surface, mass class and level the carries, the
    drops, the drop rate with its Wilson interval and the mean transport seconds of the
    carries that were placed."""
    from step_sim.cartons import MASS_CLASSES
    from step_sim.stats import wilson

    cells: dict = {}
    for cat, surface in enumerate(SURFACE_NAMES):
        cells[surface] = {}
        for cls in MASS_CLASSES:
            cells[surface][cls] = {}
            for lv in SPEED_LADDER:
                runs = [r for r in results if r["category"] == cat and r["mass_class"] == cls
                        and r["level"] == lv.index]  # fmt: skip
                carried = [r for r in runs if r["carried"]]
                drops = sum(1 for r in carried if r["dropped"])
                ci = wilson(drops, len(carried))
                times = [r["transport_s"] for r in carried if r["transport_s"] is not None]
                cells[surface][cls][str(lv.index)] = {
                    "trials": len(runs),
                    "carried": len(carried),
                    "drops": drops,
                    "rate": round(float(ci.value), 4),
                    "ci95": [round(float(ci.lo), 4), round(float(ci.hi), 4)],
                    "transport_s": round(float(np.mean(times)), 3) if times else None,
                }
    return {
        "face": DROP_FACE,
        "levels": [
            {"index": lv.index, "a_tool": lv.a_tool, "v_tool": lv.v_tool} for lv in SPEED_LADDER
        ],
        "cells": cells,
        "source": {
            "carries": carries,
            "seed": seed,
            "runs": len(results),
            "wall_s": round(wall_s, 1),
        },  # fmt: skip
    }


START_CARRIES = 189
"""Carries a start level needs: with none dropped, the upper 95 % Wilson bound of its drop
rate is z^2 / (n + z^2) = 1.99 % at n = 189 (``bridge.setup.DROP_BOUND``, 2 %)."""
START_SEED_CHILD = 5
"""Child of ``SeedSequence(seed)`` the start-level carries draw their boxes from."""


def curve_level(by_level: dict) -> int:
    """The fastest level of one (surface, mass class) cell of the curve (``{level: cell}``)
    from which every slower level carried boxes and dropped none: where a start-level
    certification begins (the bottom level where every level dropped one)."""
    bottom = len(SPEED_LADDER) - 1
    level = bottom
    for lv in range(bottom, -1, -1):
        c = by_level[str(lv)]
        if c["carried"] and c["drops"] == 0:
            level = lv
        elif c["carried"]:
            break
    return level


def start_trials(cells: dict, seed_rng, needed: int) -> list[dict]:
    """The carries the uncertified ``cells`` ({(category, class): {"level", "carried"}})
    still need at their level: new boxes of the class, each carried once by its top face."""
    from step_sim.calibrate.plan import floor_position, planned_trial
    from step_sim.cartons import draw_dims_in_class

    out = []
    for (cat, cls), cell in sorted(cells.items()):
        for b in range(max(0, needed - cell["carried"])):
            dims = draw_dims_in_class(seed_rng, cls)
            pos = floor_position(seed_rng, DROP_FACE, dims)
            out.append(
                planned_trial(DROP_FACE, cat, cell["level"], dims, pos, box=b, stage="start")
            )
    return out


def certify_start_levels(block: dict, seed: int, needed: int, workers: int, ray, log):
    """The start level of each (surface, mass class): from :func:`curve_level`, more carries
    at that level until ``needed`` carried it; a level that drops a box gives way to the
    next slower one (its curve carries count, then more), until the upper 95 % Wilson bound
    of the drops at a level is <= ``bridge.setup.DROP_BOUND`` or the bottom level is
    reached (then reported as not certified). -> (``start`` block, the extra trials)."""
    from step_sim.bridge.setup import DROP_BOUND
    from step_sim.calibrate.run import run_plan
    from step_sim.stats import wilson

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(START_SEED_CHILD + 1)[-1])
    cells, done, runs = {}, {}, []
    for cat, surface in enumerate(SURFACE_NAMES):
        for cls, by_level in block["cells"][surface].items():
            lv = curve_level(by_level)
            c = by_level[str(lv)]
            cells[(cat, cls)] = {"level": lv, "carried": c["carried"], "drops": c["drops"]}
    bottom = len(SPEED_LADDER) - 1
    while cells:
        plan = start_trials(cells, rng, needed)
        plan.sort(key=lambda t: (t["dims"], t["category"], t["level"], t["box"]))
        results = run_plan(plan, run_drop_trial, "start-level carries", workers, ray, log)[0]
        runs += results
        fresh = dict.fromkeys(cells, 0)
        for r in results:
            key = (r["category"], r["mass_class"])
            cells[key]["carried"] += bool(r["carried"])
            cells[key]["drops"] += bool(r["dropped"])
            fresh[key] += bool(r["carried"])
        for key, cell in list(cells.items()):
            upper = wilson(cell["drops"], cell["carried"]).hi if cell["carried"] else 1.0
            record = {
                **cell,
                "upper": round(float(upper), 4),
                "certified": bool(upper <= DROP_BOUND),
            }
            if upper <= DROP_BOUND:
                done[key] = record
            elif cell["drops"] and cell["level"] < bottom:
                lv = cell["level"] + 1  # slower: its curve carries count, then more
                c = block["cells"][SURFACE_NAMES[key[0]]][key[1]][str(lv)]
                cells[key] = {"level": lv, "carried": c["carried"], "drops": c["drops"]}
                continue
            elif not cell["drops"] and cell["carried"] < needed and fresh[key]:
                continue  # some boxes were not carried: top up
            else:  # dropped at the bottom level, too few carries asked, or none tried
                done[key] = record
            del cells[key]
    start = {surface: {} for surface in SURFACE_NAMES}
    for (cat, cls), cell in sorted(done.items()):
        start[SURFACE_NAMES[cat]][cls] = cell
    return {"bound": DROP_BOUND, "needed": needed, "cells": start}, runs


def calibrate_drops(
    carries: int,
    seed: int,
    workers: int = 2,
    ray=None,
    log=print,
    start_carries: int = 0,
    seal_scale: float = 1.0,
):
    """Run :func:`drop_plan` on a backend -> (``drops`` block, trial results); with
    ``start_carries`` also :func:`certify_start_levels` (the block's ``start``).
    ``seal_scale``: every carry's cell grips with ``SealModel.scaled(seal_scale)`` (the seal
    sensitivity study; recorded in the block's ``source`` when not 1); the start levels
    are certified at the shipped seal only (a one-line ``ConfigError`` with both)."""
    from step_sim.calibrate.run import run_plan
    from step_sim.errors import ConfigError

    plan = drop_plan(carries, seed, seal_scale)  # range checks, before any trial runs
    seal_scale = float(seal_scale)
    if start_carries and seal_scale != 1.0:
        raise ConfigError(
            f"start levels are certified at the shipped seal: drop --start-carries or "
            f"--seal-scale {seal_scale:g}"
        )
    # equal boxes in a row on one worker: each reuses its compiled cell
    plan.sort(key=lambda t: (t["dims"], t["category"], t["level"], t["box"]))
    results, wall, commit = run_plan(plan, run_drop_trial, "drop trials", workers, ray, log)
    block = drop_block(results, carries, seed, wall)
    block["source"]["commit"] = commit
    if seal_scale != 1.0:
        block["source"]["seal_scale"] = seal_scale
    if start_carries:
        t0 = time.time()
        block["start"], extra = certify_start_levels(block, seed, start_carries, workers, ray, log)
        block["start"]["wall_s"] = round(time.time() - t0, 1)
        results = results + extra
    return block, results


def write_drop_outputs(table: dict, runs: list[dict], out) -> tuple:
    """Write ``table`` (with its ``drops`` block) to ``out``, the drop trials beside it
    (``<stem>_drops_trials.json``) and their report (``<stem>_drops_report.md``)."""
    from step_sim.calibrate.run import write_term_outputs

    return write_term_outputs(table, runs, out, "drops", drop_report(table["drops"]))


PAPER_TAPED = (8, 10, 3.0)
"""The paper's real cell: 8 of 10 taped boxes lost at a 3 s transport."""


def drop_report(block: dict) -> str:
    """The ``drops`` block as markdown: per surface a table of drop rates by mass class
    and level, each level's transport time, and the paper's taped figure beside the level
    whose transport is nearest 3 s."""
    from step_sim.cartons import MASS_CLASSES
    from step_sim.stats import wilson

    src = block.get("source", {})
    lines = [
        "# Drop-rate curve (forced speed levels, load rule off)",
        "",
        f"{src.get('carries', '?')} boxes per mass class, each carried by its {block['face']} "
        f"face at every level of the ladder in every surface category ({src.get('runs', '?')} "
        f"trials, seed {src.get('seed', '?')}, {src.get('wall_s', '?')} s wall, commit "
        f"{src.get('commit', '?')}). One attempt each; a cell is drops / carries [95 % Wilson "
        "interval] (carries: trials whose box left the belt; the rest were not tried: no "
        "grip holds the box even at the slowest level). Transport: mean seconds from the "
        "grasp to the release of the placed carries.",
        "",
    ]
    if src.get("seal_scale") is not None:
        lines[-1:] = [
            "",
            f"Seal: the taped and labelled seal efficiencies times {src['seal_scale']:g} "
            "(``SealModel.scaled``; the seal sensitivity study), smooth ideal.",
            "",
        ]
    levels = block["levels"]
    head = (
        "| surface | class | "
        + " | ".join(f"L{lv['index']} ({lv['a_tool']:g} m/s^2)" for lv in levels)
        + " |"
    )
    lines += [head, "|---|---|" + "---|" * len(levels)]
    for surface in SURFACE_NAMES:  # the table's order, whatever order the JSON kept
        by_class = block["cells"][surface]
        for cls in MASS_CLASSES:
            row = []
            for lv in levels:
                c = by_class[cls][str(lv["index"])]
                if c["carried"] == 0:
                    row.append(f"- (0 of {c['trials']})")
                    continue
                lo, hi = c["ci95"]
                row.append(f"{c['drops']}/{c['carried']} [{100 * lo:.0f}-{100 * hi:.0f} %]")
            lines.append(f"| {surface} | {cls} | " + " | ".join(row) + " |")
    lines += ["", "| level | mean transport s (the mean of the cells' means) |", "|---|---|"]
    nearest, best = None, None
    for lv in levels:
        times = [c["transport_s"] for by_class in block["cells"].values()
                 for cls in by_class.values() for k, c in cls.items()
                 if int(k) == lv["index"] and c["transport_s"] is not None]  # fmt: skip
        t = float(np.mean(times)) if times else None
        lines.append(
            f"| L{lv['index']} | {t:.2f} |" if t is not None else f"| L{lv['index']} | - |"
        )
        if t is not None and (best is None or abs(t - PAPER_TAPED[2]) < best):
            nearest, best = lv["index"], abs(t - PAPER_TAPED[2])
    if nearest is not None and "taped" in block["cells"]:
        taped = [block["cells"]["taped"][cls][str(nearest)] for cls in MASS_CLASSES]
        drops, carried = sum(c["drops"] for c in taped), sum(c["carried"] for c in taped)
        ci = wilson(drops, carried)
        paper = wilson(PAPER_TAPED[0], PAPER_TAPED[1])
        lines += [
            "",
            f"Like with like: taped boxes carried at L{nearest}, the level whose transport is "
            f"nearest the paper's {PAPER_TAPED[2]:g} s: {drops} of {carried} lost "
            f"({100 * ci.value:.0f} % [{100 * ci.lo:.0f}, {100 * ci.hi:.0f}]); the paper's "
            f"cell: {PAPER_TAPED[0]} of {PAPER_TAPED[1]} ({100 * paper.value:.0f} % "
            f"[{100 * paper.lo:.0f}, {100 * paper.hi:.0f}]).",
        ]
    start = block.get("start")
    if start:
        lines += [
            "",
            f"## Start levels (upper 95 % Wilson bound of the drop rate <= "
            f"{100 * start['bound']:g} %)",
            "",
            f"Per surface and mass class, the fastest level from which the curve dropped "
            f"nothing, carried until {start['needed']} boxes had left the belt at it (new "
            f"boxes of the class, top face, load rule off, one attempt; {start.get('wall_s', '?')}"
            " s wall); a level that drops a box gives way to the next slower one. Physics "
            "episodes start each action no faster (``EpisodeSpec.drop_floor``); the load rule "
            "may still carry it slower.",
            "",
            "| surface | class | start level | drops / carried | upper 95 % | certified |",
            "|---|---|---|---|---|---|",
        ]
        for surface in SURFACE_NAMES:
            for cls in MASS_CLASSES:
                c = start["cells"].get(surface, {}).get(cls)
                if c is None:
                    continue
                lines.append(
                    f"| {surface} | {cls} | L{c['level']} | {c['drops']}/{c['carried']} | "
                    f"{100 * c['upper']:.1f} % | {'yes' if c['certified'] else 'no'} |"
                )
    return "\n".join(lines) + "\n"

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

from step_sim.control.speed import SPEED_LADDER

DROP_FACE = "top"
"""The face every drop trial grips (the seal of the other faces differs by their cups,
which the main plan's face rows price; the curve isolates speed x surface x mass)."""
DROP_SEED_CHILD = 4
"""Child of ``SeedSequence(seed)`` the drop plan draws from (0..3 are the main plan's,
the low boxes', the quick plan's and the fidelity study's)."""
SURFACE_NAMES = ("smooth", "taped", "labeled")
"""Surface categories by index (``sim.gripper.SealModel``)."""


def drop_plan(carries: int, seed: int) -> list[dict]:
    """The seeded drop trials: per mass class ``carries`` boxes, each at every level of
    the speed ladder in every surface category (54 trials per box triple of classes)."""
    from step_sim.calibrate.plan import CATEGORIES, _floor_position, _trial
    from step_sim.cartons import MASS_CLASSES, draw_dims_in_class
    from step_sim.errors import ConfigError

    if isinstance(carries, bool) or not isinstance(carries, int) or carries < 1:
        raise ConfigError(f"drop carries {carries!r} must be an integer >= 1")
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(DROP_SEED_CHILD + 1)[-1])
    out = []
    for cls in MASS_CLASSES:
        for b in range(carries):
            dims = draw_dims_in_class(rng, cls)
            pos = _floor_position(rng, DROP_FACE, dims)
            for cat in CATEGORIES:
                for lv in SPEED_LADDER:
                    out.append(_trial(DROP_FACE, cat, lv.index, dims, pos, box=b))
    return out


def run_drop_trial(trial: dict) -> dict:
    """One forced-level carry (load rule off, one attempt) in a fresh episode of its cell."""
    from step_sim.calibrate.trial import env_for, execute_trial
    from step_sim.control.executor_config import ExecutorConfig
    from step_sim.control.outcome import Outcome

    t0 = time.time()
    config = ExecutorConfig(retreat=False, load_speed=False, retry_limit=1)
    m, _ = execute_trial(env_for(trial["dims"], trial["category"]), trial, config=config)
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


def calibrate_drops(carries: int, seed: int, workers: int = 2, ray=None, log=print):
    """Run :func:`drop_plan` on a backend -> (``drops`` block, trial results)."""
    from step_sim.calibrate.run import run_plan

    plan = drop_plan(carries, seed)
    # equal boxes in a row on one worker: each reuses its compiled cell
    plan.sort(key=lambda t: (t["dims"], t["category"], t["level"], t["box"]))
    results, wall, commit = run_plan(plan, run_drop_trial, "drop trials", workers, ray, log)
    block = drop_block(results, carries, seed, wall)
    block["source"]["commit"] = commit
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
    return "\n".join(lines) + "\n"

"""The calibration's markdown report: the measured table with its 95 % intervals, beside
the paper's real-cell figures and vendor facts.

Every figure in the report comes from the table or the trials it is written with; the
reference figures are quoted constants below, with their sources. Rates carry Wilson
intervals and means percentile-bootstrap intervals (``step_sim.stats``), as in the table.
"""

from __future__ import annotations

import json
import re

import numpy as np

from step_sim.calibrate.plan import CATEGORIES, FACES, LOW_FACES
from step_sim.control.outcome import Outcome
from step_sim.stats import bootstrap_mean, wilson

# Paper, "Real World Experiments": transport 3 s smooth / 6 s taped-plastic / 10 s labeled;
# reorientation +6 s front, +12 s side; back infeasible, assigned 100 s.
PAPER_TRANSPORT = {0: 3.0, 1: 6.0, 2: 10.0}
PAPER_REORIENT = {"top": 0.0, "front": 6.0, "left": 12.0, "right": 12.0}
PAPER_BACK = 100.0
PAPER_TAPE_FAILS = (8, 10)
"""Paper: 8 of 10 fast (3 s) transports of taped boxes failed before it slowed them."""
DEXNET3_BASIC_SUCCESS = 0.98
"""Dex-Net 3.0 (Mahler et al., ICRA 2018): 98 % suction grasp success on its Basic objects."""
CASE_HANDLING_S = (4.5, 13.0)
"""Vendor cycle times of case-handling robots, seconds per case (issue #10)."""
SURFACES = {0: "smooth", 1: "taped", 2: "labeled"}


def _ci(e: dict, key: str, fmt: str = ".2f") -> str:
    """``value [lo, hi]`` of a table entry's figure and its ``<key>_ci``."""
    v, ci = e.get(key), e.get(f"{key}_ci")
    if v is None:
        return "-"
    return f"{v:{fmt}}" if not ci else f"{v:{fmt}} [{ci[0]:{fmt}}, {ci[1]:{fmt}}]"


def _paper_total(face: str, cat: int) -> float:
    return PAPER_BACK if face == "back" else PAPER_REORIENT[face] + PAPER_TRANSPORT[cat]


def _cells(table: dict):
    """(face, category, entry) for the cells the table has, in face-then-category order."""
    for face in FACES:
        for cat in CATEGORIES:
            e = table["faces"].get(face, {}).get(str(cat))
            if e is not None:
                yield face, cat, e


def _chosen(main: list[dict], table: dict, face: str, cat: int) -> list[dict]:
    """The main trials of a cell at the table's chosen start level."""
    lv = int(table["faces"][face][str(cat)]["speed_level"])
    return [r for r in main if r["face"] == face and r["category"] == cat and r["level"] == lv]


def _fallback(table: dict) -> str:
    fb = next(e for _, _, e in _cells(table)).get("fallback_s")
    return "-" if fb is None else f"{fb:.1f} s"


def _mean(values) -> str:
    return f"{np.mean(values):.2f}" if len(values) else "-"


def report_markdown(table: dict, results: list[dict]) -> str:
    """Markdown report: the calibrated table beside the paper's real-cell figures."""
    main = [r for r in results if r.get("size_class") is None]
    lines = [
        "# Calibrated time costs vs the paper's real cell",
        "",
        f"Source: {json.dumps(table['source'])}",
        "",
        "Per face and surface category at the start level the table chose (lowest expected "
        "time; with one start level, level 0: the executor's load rule picks each carry's "
        "speed). **fail**: first attempt failed; **placed**: the cell finished the action; "
        "**mean s**: expected action time, retries included, a trial the cell could not "
        "finish counted as its burned time plus the fallback (the slowest action the "
        f"calibration completed, {_fallback(table)}). Brackets: 95 % intervals (Wilson "
        "for rates, percentile bootstrap of the mean over trials for seconds). Reorient / "
        "transport: means over placed trials. Paper s: reorientation + transport of the "
        "paper's real cell (back: its 100 s penalty for an infeasible face).",
        "",
        "| face | surface | level | n | fail rate | placed rate | mean s | placed mean s | "
        "retries | reorient s | transport s | paper s |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for face, cat, e in _cells(table):
        sel = _chosen(main, table, face, cat)
        placed = [r for r in sel if r["placed"]]
        lines.append(
            f"| {face} | {SURFACES[cat]} | {int(e['speed_level'])} | {e['n']} | "
            f"{_ci(e, 'fail_rate')} | {_ci(e, 'placed_rate')} | {_ci(e, 'mean', '.1f')} | "
            f"{_ci(e, 'mean_placed', '.1f')} | {e['retries']:.2f} | "
            f"{_mean([r['reorient_s'] for r in placed])} | "
            f"{_mean([r['transport_s'] for r in placed])} | {_paper_total(face, cat):.0f} |"
        )
    lines += _mass_section(table)
    lines += _level_section(table, main)
    lines += _low_section(table, results)
    lines += _references(table, main)
    lines += _failure_reasons(results)
    return "\n".join(lines) + "\n"


def _mass_section(table: dict) -> list[str]:
    """Per face x surface x mass class: the table's ``mass`` blocks."""
    mc = table.get("mass_classes")
    if not mc:
        return []
    edges = mc["edges_kg"]
    bounds = [f"< {edges[0]:g} kg"]
    bounds += [f"{a:g}-{b:g} kg" for a, b in zip(edges, edges[1:], strict=False)]
    bounds += [f">= {edges[-1]:g} kg"]
    names = ", ".join(f"{n} {b}" for n, b in zip(mc["names"], bounds, strict=True))
    lines = [
        "",
        "## By mass class",
        "",
        f"Classes ({names}): {mc['derivation']}. Each class's boxes are drawn from the item "
        "stream restricted to the class; the table prices an item by its class's mean. "
        "Carry levels: how many placed trials the load rule carried at each speed level.",
        "",
        "| face | surface | class | n | fail rate | placed rate | mean s | carry levels |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for face, cat, e in _cells(table):
        for cls in mc["names"]:
            m = e.get("mass", {}).get(cls)
            if m is None:
                continue
            used = " ".join(f"L{lv}:{k}" for lv, k in m.get("levels_used", {}).items()) or "-"
            lines.append(
                f"| {face} | {SURFACES[cat]} | {cls} | {m['n']} | {_ci(m, 'fail_rate')} | "
                f"{_ci(m, 'placed_rate')} | {_ci(m, 'mean', '.1f')} | {used} |"
            )
    return lines


def _level_section(table: dict, main: list[dict]) -> list[str]:
    """First-attempt failure rate per start level (only with a ``--levels`` sweep)."""
    levels = sorted({r["level"] for r in main})
    if len(levels) < 2:
        return []
    lines = ["", "## First-attempt failure rate by start level (mean s)", ""]
    lines.append("| face | surface | " + " | ".join(f"L{lv}" for lv in levels) + " |")
    lines.append("|---|---|" + "---|" * len(levels))
    for face, cat, e in _cells(table):
        row = e["levels"]
        cells = [
            f"{_ci(row[str(lv)], 'fail_rate')} ({row[str(lv)]['mean']:.1f} s)"
            if str(lv) in row
            else "-"
            for lv in levels
        ]
        lines.append(f"| {face} | {SURFACES[cat]} | " + " | ".join(cells) + " |")
    return lines


def _low_section(table: dict, results: list[dict]) -> list[str]:
    """Side faces of low boxes (one cell high): their own trials and table entries."""
    low = table.get("low_box_faces")
    if not low:
        return []
    lines = [
        "",
        f"## Side faces of boxes <= {low['max_h_cells']} cell high",
        "",
        "Boxes one cell (76 mm) high on the conveyor, so every side face is one cell high; "
        "the table's `low_box_faces` block prices such faces with these means instead of "
        "the face's own row.",
        "",
        "| face | surface | n | placed rate | mean s | not graspable | face row mean s |",
        "|---|---|---|---|---|---|---|",
    ]
    for face in LOW_FACES:
        for cat in CATEGORIES:
            e = low["faces"].get(face, {}).get(str(cat))
            if e is None:
                continue
            sel = [r for r in results if r.get("size_class") == "low" and r["face"] == face
                   and r["category"] == cat]  # fmt: skip
            ng = sum(1 for r in sel if r.get("outcome") == Outcome.NOT_GRASPABLE)
            lines.append(
                f"| {face} | {SURFACES[cat]} | {e['n']} | {_ci(e, 'placed_rate')} | "
                f"{_ci(e, 'mean', '.1f')} | {ng} | {table['faces'][face][str(cat)]['mean']:.1f} |"
            )
    return lines


def _pooled(main: list[dict], table: dict, face: str, cats=CATEGORIES) -> list[dict]:
    return [r for c in cats if str(c) in table["faces"].get(face, {})
            for r in _chosen(main, table, face, c)]  # fmt: skip


def _references(table: dict, main: list[dict]) -> list[str]:
    """The measured figures beside the paper's cell and the vendor facts."""
    lines = ["", "## Beside the paper's cell and vendor figures", ""]
    top = _pooled(main, table, "top")
    if top:
        ok = sum(1 for r in top if r["retries"] == 0)
        placed = sum(1 for r in top if r["placed"])
        lines.append(
            f"- **Suction success** (Dex-Net 3.0: {100 * DEXNET3_BASIC_SUCCESS:.0f} % on its "
            f"Basic objects): top-face first attempts succeed "
            f"{wilson(ok, len(top)).scaled(100).text('.0f')} % of {len(top)} trials, all "
            f"surfaces and masses; the action finishes in "
            f"{wilson(placed, len(top)).scaled(100).text('.0f')} %."
        )
    smooth = [r for r in _pooled(main, table, "top", (0,)) if r["placed"]]
    if smooth:
        tr = bootstrap_mean([r["transport_s"] for r in smooth])
        tot = bootstrap_mean([r["total_s"] for r in smooth])
        lines.append(
            f"- **Smooth top-face transport** (paper: {PAPER_TRANSPORT[0]:.0f} s): "
            f"{tr.text('.1f')} s; the whole action (approach from home, vacuum dwell, "
            f"transport, release) {tot.text('.1f')} s, which the paper times apart."
        )
    for cat in (1, 2):
        sel = _pooled(main, table, "top", (cat,))
        if sel:
            fails = sum(1 for r in sel if r["retries"] > 0)
            why = (
                f"{PAPER_TAPE_FAILS[0]} of {PAPER_TAPE_FAILS[1]} fast (3 s) transports failed, "
                if cat == 1
                else ""
            )
            lines.append(
                f"- **{SURFACES[cat].capitalize()} top faces** (paper: {why}slowed to a fixed "
                f"{PAPER_TRANSPORT[cat]:.0f} s): first attempts fail "
                f"{wilson(fails, len(sel)).scaled(100).text('.0f')} % of {len(sel)} here, "
                "with the carry speed chosen from the load."
            )
    placed = [r for r in main if r["placed"]]
    if placed:
        lo, hi = CASE_HANDLING_S
        inside = sum(1 for r in placed if lo <= r["total_s"] <= hi)
        lines.append(
            f"- **Cycle time** (case-handling robots: ~{lo:g}-{hi:g} s per case): "
            f"{wilson(inside, len(placed)).scaled(100).text('.0f')} % of the {len(placed)} "
            "placed actions take that long; cell means by face: "
            + ", ".join(
                f"{f} {bootstrap_mean([r['total_s'] for r in placed if r['face'] == f]).text()} s"
                for f in FACES
                if any(r["face"] == f for r in placed)
            )
            + " (placed trials only)."
        )
    for face in ("front", "left", "right"):
        ro = [r["reorient_s"] for r in placed if r["face"] == face]
        if ro:
            lines.append(
                f"- **Reorientation, {face}** (paper: +{PAPER_REORIENT[face]:.0f} s): "
                f"{bootstrap_mean(ro).text()} s, the timed wrist-turn segment plus any staging "
                "detour (docs/design.md)."
            )
    back = _pooled(main, table, "back")
    if back:
        ok = sum(1 for r in back if r["placed"])
        lines.append(
            f"- **Back face** (paper: infeasible, {PAPER_BACK:.0f} s): placed in "
            f"{wilson(ok, len(back)).scaled(100).text('.0f')} % of {len(back)} trials (the "
            "staging table lets the arm turn the box); an unfinished trial costs its burned "
            "time plus the measured fallback, no 100 s constant."
        )
    return lines


def _failure_reasons(results: list[dict]) -> list[str]:
    """Final outcome per face (main trials), then every failed attempt's reason with its
    numbers (masses, safety factors) folded to ``#`` so that equal causes count together."""
    main = [r for r in results if r.get("size_class") is None]
    outcomes = sorted({r.get("outcome", "-") for r in main})
    lines = ["", "## Final outcome of the main trials", ""]
    lines += ["| face | " + " | ".join(outcomes) + " |", "|---|" + "---|" * len(outcomes)]
    for face in FACES:
        got = [r.get("outcome", "-") for r in main if r["face"] == face]
        if got:
            lines.append(f"| {face} | " + " | ".join(str(got.count(o)) for o in outcomes) + " |")
    reasons: dict[str, int] = {}
    for r in results:
        for f in r.get("failures", []):
            key = re.sub(r"\d+(\.\d+)?", "#", f.split(" at level")[0].split(" (")[0])
            reasons[key] = reasons.get(key, 0) + 1
    lines += ["", "## Failure reasons (all attempts, all trials)", ""]
    return lines + [f"- {k}: {v}" for k, v in sorted(reasons.items(), key=lambda kv: -kv[1])]

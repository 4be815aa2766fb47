"""Aggregate calibration trials into the ``step-sim.costs/1`` table and write it.

A trial is one executed action: ``{"face", "category", "level", "total_s", "retries",
"placed", ...}`` where ``level`` is the speed level the attempt *started* at (the
executor steps down the ladder after each failure). Per face and surface category the
table keeps the starting level that places the box most often and, among those, has the
lowest mean time (retries included); under ``"levels"`` are the figures of every level
tried, so a reader can see the trade-off.

Trials with ``"size_class": "low"`` (boxes :data:`LOW_H_CELLS` high on the conveyor, so
a side face is one cell high) are left out of ``faces`` and aggregated the same way into
the table's ``low_box_faces`` block, which the packing ``TableCost`` reads for such boxes.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from step_sim.errors import RecordError
from step_sim.files import write_json

SCHEMA = "step-sim.costs/1"
FACE_NAMES = ("top", "front", "back", "left", "right")
CATEGORIES = ("0", "1", "2")
LOW_H_CELLS = 1
"""A box at most this many cells high is *low*: its side faces are one cell high."""


def _stats(trials: list[dict]) -> dict:
    """Figures of one (face, category, starting level) group; ``mean`` is filled later."""
    placed = [tr for tr in trials if tr["placed"]]
    lost = [tr for tr in trials if not tr["placed"]]
    t = np.array([tr["total_s"] for tr in placed], dtype=float)
    r = np.array([tr["retries"] for tr in trials], dtype=float)
    every = np.array([tr["total_s"] for tr in trials], dtype=float)
    return {
        "mean_placed": round(float(t.mean()), 4) if len(t) else None,
        "std": round(float(t.std()), 4) if len(t) else 0.0,
        "mean_unplaced": round(float(np.mean([tr["total_s"] for tr in lost])), 4) if lost else None,
        # failure rate of the first attempt at this level (what a fixed-speed cell sees)
        "fail_rate": round(float(np.mean(r > 0)), 4),
        "retries": round(float(r.mean()), 4),
        "placed_rate": round(len(placed) / len(trials), 4),
        "mean_all": round(float(every.mean()), 4),
        "n": len(trials),
    }


def _expected(st: dict, fallback: float) -> float:
    """Expected seconds of the action: placed trials at their measured time; a trial the
    cell could not finish costs the time it burned plus a measured fallback pick."""
    pr = st["placed_rate"]
    placed = st["mean_placed"] if st["mean_placed"] is not None else 0.0
    lost = st["mean_unplaced"] if st["mean_unplaced"] is not None else 0.0
    return pr * placed + (1.0 - pr) * (lost + fallback)


def aggregate(trials: list[dict], fallback_s: float | None = None) -> dict[str, dict[str, dict]]:
    """faces -> category -> entry (mean, std, fail_rate, retries, speed_level, n, levels).

    ``mean`` is the expected time of the action, retries included. A trial that ended
    unplaced (face unreachable even via staging, or the box lost at every level) counts
    with the time it burned plus the *fallback*: the slowest action time the cell did
    complete in this calibration (a measured figure standing in for the manual recovery
    the cell cannot time; the paper uses a fixed 100 s for its infeasible face).
    """
    groups: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for tr in trials:
        groups[(str(tr["face"]), str(tr["category"]), int(tr["level"]))].append(tr)
    stats = {key: _stats(g) for key, g in groups.items()}
    done = [tr["total_s"] for tr in trials if tr["placed"]]
    slowest = (max(done) if done else 0.0) if fallback_s is None else float(fallback_s)
    fallback = dict.fromkeys(CATEGORIES, slowest)
    faces: dict[str, dict[str, dict]] = {}
    for face in FACE_NAMES:
        for cat in CATEGORIES:
            levels = {}
            for (f, c, lv), st in stats.items():
                if f == face and c == cat:
                    levels[lv] = dict(st, mean=round(_expected(st, fallback[cat]), 4))
            if not levels:
                continue
            # fastest on average once retries (and unfinished trials) are counted
            best = min(levels, key=lambda lv: levels[lv]["mean"])
            entry = dict(levels[best])
            entry["speed_level"] = float(best)
            entry["fallback_s"] = round(fallback[cat], 4)
            entry["levels"] = {str(lv): levels[lv] for lv in sorted(levels)}
            faces.setdefault(face, {})[cat] = entry
    return faces


def build_table(trials: list[dict], source: dict) -> dict:
    """The full ``step-sim.costs/1`` document; ``scale`` is the largest mean (s)."""
    main = [tr for tr in trials if tr.get("size_class") is None]
    low = [tr for tr in trials if tr.get("size_class") == "low"]
    faces = aggregate(main)
    missing = [f"{f}/{c}" for f in FACE_NAMES for c in CATEGORIES if c not in faces.get(f, {})]
    if missing:
        raise RecordError(f"calibration has no trials for: {', '.join(missing)}")
    scale = max(e["mean"] for cats in faces.values() for e in cats.values())
    table = {"schema": SCHEMA, "units": "s", "scale": scale, "source": source, "faces": faces}
    if low:
        # the same fallback as the main table (its slowest completed action)
        fallback = next(iter(next(iter(faces.values())).values()))["fallback_s"]
        table["low_box_faces"] = {"max_h_cells": LOW_H_CELLS, "faces": aggregate(low, fallback)}
    return table


def write_table(path: str | Path, table: dict) -> Path:
    """Write ``table`` as JSON (creating parent folders); returns the path."""
    if table.get("schema") != SCHEMA:
        raise RecordError(f"cost table schema {table.get('schema')!r}; expected {SCHEMA!r}")
    return write_json(path, table, sort_keys=True)

"""Aggregate calibration trials into the ``step-sim.costs/1`` table and write it.

A trial is one executed action: ``{"face", "category", "level", "total_s", "retries",
"placed", ...}`` where ``level`` is the speed level the attempt *started* at (the
executor steps down the ladder after each failure). Per face and surface category the
table keeps the starting level that places the box most often and, among those, has the
lowest mean time (retries included); under ``"levels"`` are the figures of every level
tried, so a reader can see the trade-off.
"""

from __future__ import annotations

import json
from collections import defaultdict
from pathlib import Path

import numpy as np

from step_sim.errors import RecordError

SCHEMA = "step-sim.costs/1"
FACE_NAMES = ("top", "front", "back", "left", "right")
CATEGORIES = ("0", "1", "2")


def _stats(trials: list[dict]) -> dict:
    """Figures of one (face, category, starting level) group.

    ``mean``/``std`` are over the trials that ended placed (retries included): the time
    this action takes when the cell can do it. A face the cell could not do in any trial
    keeps the time those trials burned (``placed_rate`` 0 says so); nothing is invented.
    """
    placed = [tr for tr in trials if tr["placed"]]
    basis = placed or trials
    t = np.array([tr["total_s"] for tr in basis], dtype=float)
    r = np.array([tr["retries"] for tr in trials], dtype=float)
    every = np.array([tr["total_s"] for tr in trials], dtype=float)
    return {
        "mean": round(float(t.mean()), 4),
        "std": round(float(t.std()), 4),
        # failure rate of the first attempt at this level (what a fixed-speed cell sees)
        "fail_rate": round(float(np.mean(r > 0)), 4),
        "retries": round(float(r.mean()), 4),
        "placed_rate": round(len(placed) / len(trials), 4),
        "mean_all": round(float(every.mean()), 4),
        "n": len(trials),
    }


def aggregate(trials: list[dict]) -> dict[str, dict[str, dict]]:
    """faces -> category -> entry (mean, std, fail_rate, retries, speed_level, n, levels)."""
    groups: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for tr in trials:
        groups[(str(tr["face"]), str(tr["category"]), int(tr["level"]))].append(tr)
    faces: dict[str, dict[str, dict]] = {}
    for face in FACE_NAMES:
        for cat in CATEGORIES:
            levels = {lv: _stats(g) for (f, c, lv), g in groups.items() if f == face and c == cat}
            if not levels:
                continue
            # Most often placed, then fastest on average once retries are counted.
            best = min(levels, key=lambda lv: (-levels[lv]["placed_rate"], levels[lv]["mean"]))
            entry = dict(levels[best])
            entry["speed_level"] = float(best)
            entry["levels"] = {str(lv): levels[lv] for lv in sorted(levels)}
            faces.setdefault(face, {})[cat] = entry
    return faces


def build_table(trials: list[dict], source: dict) -> dict:
    """The full ``step-sim.costs/1`` document; ``scale`` is the largest mean (s)."""
    faces = aggregate(trials)
    missing = [f"{f}/{c}" for f in FACE_NAMES for c in CATEGORIES if c not in faces.get(f, {})]
    if missing:
        raise RecordError(f"calibration has no trials for: {', '.join(missing)}")
    scale = max(e["mean"] for cats in faces.values() for e in cats.values())
    return {"schema": SCHEMA, "units": "s", "scale": scale, "source": source, "faces": faces}


def write_table(path: str | Path, table: dict) -> Path:
    """Write ``table`` as JSON (creating parent folders); returns the path."""
    if table.get("schema") != SCHEMA:
        raise RecordError(f"cost table schema {table.get('schema')!r}; expected {SCHEMA!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(table, indent=2, sort_keys=True) + "\n")
    return path

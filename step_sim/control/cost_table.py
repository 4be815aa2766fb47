"""Aggregate calibration trials into the ``step-sim.costs/1`` table and write it.

A trial is one executed action: ``{"face", "category", "level", "dims", "total_s",
"retries", "placed", ...}`` where ``level`` is the speed level the action *started* at
(with ``ExecutorConfig.load_speed`` the load rule may carry it slower, recorded as
``level_used``; after a failure the executor steps down the ladder). Per face and surface
category the table keeps the starting level with the lowest expected time (retries and
unfinished trials included); under ``"levels"`` are the figures of every level tried.

Every group of trials gets the same figures (:func:`group_stats`), with 95 % intervals
from :mod:`step_sim.stats`: Wilson for the rates (``fail_rate_ci``, ``placed_rate_ci``,
from the counts ``fails`` and ``placed``), a seeded percentile bootstrap for the means
(``mean_ci``, ``mean_placed_ci``). Per face and category, ``"mass"`` holds the figures of
the chosen level's trials per mass class (``step_sim.cartons``: a trial's class is that of
its box's mass, computed from ``dims``), and the table's ``"mass_classes"`` names the
classes and their edges, so the packing ``TableCost`` can price an item by its class.

Trials with ``"size_class": "low"`` (boxes :data:`LOW_H_CELLS` high on the conveyor, so
a side face is one cell high) are left out of ``faces`` and aggregated the same way into
the table's ``low_box_faces`` block, which the packing ``TableCost`` reads for such boxes.
"""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path

import numpy as np

from step_sim.cartons import (
    CARTON_DENSITY,
    CELL_M,
    CLEARANCE_M,
    FACES,
    MASS_CLASSES,
    MASS_EDGES_KG,
    carton_mass,
    mass_class,
)
from step_sim.errors import RecordError
from step_sim.files import write_json
from step_sim.stats import bootstrap_mean, wilson

SCHEMA = "step-sim.costs/1"
CATEGORIES = ("0", "1", "2")
LOW_H_CELLS = 1
"""A box at most this many cells high is *low*: its side faces are one cell high."""


def _r(x: float | None) -> float | None:
    return None if x is None else round(float(x), 4)


def _ci(interval) -> list[float]:
    return [_r(interval.lo), _r(interval.hi)]


def trial_cost(trial: dict, fallback: float) -> float:
    """Seconds a trial costs the cell: its measured time, plus the measured ``fallback``
    pick when the cell could not finish it (the box is then placed by the fallback)."""
    return float(trial["total_s"]) + (0.0 if trial["placed"] else float(fallback))


def group_stats(trials: list[dict], fallback: float) -> dict:
    """The figures of one group of trials, with their 95 % intervals.

    ``mean`` is the expected seconds of the action (the mean :func:`trial_cost`);
    ``fail_rate`` is the share whose first attempt failed (what a fixed-speed cell sees).
    """
    placed = [tr for tr in trials if tr["placed"]]
    lost = [tr for tr in trials if not tr["placed"]]
    t = np.array([tr["total_s"] for tr in placed], dtype=float)
    r = np.array([tr["retries"] for tr in trials], dtype=float)
    n, fails = len(trials), int(np.sum(r > 0))
    cost = bootstrap_mean([trial_cost(tr, fallback) for tr in trials])
    out = {
        "n": n,
        "fails": fails,
        "fail_rate": _r(fails / n),
        "fail_rate_ci": _ci(wilson(fails, n)),
        "placed": len(placed),
        "placed_rate": _r(len(placed) / n),
        "placed_rate_ci": _ci(wilson(len(placed), n)),
        "mean": _r(cost.value),
        "mean_ci": _ci(cost),
        "mean_placed": _r(t.mean()) if len(t) else None,
        "mean_placed_ci": _ci(bootstrap_mean(t)) if len(t) else None,
        "std": _r(t.std()) if len(t) else 0.0,
        "mean_unplaced": _r(np.mean([tr["total_s"] for tr in lost])) if lost else None,
        "mean_all": _r(np.mean([tr["total_s"] for tr in trials])),
        "retries": _r(r.mean()),
    }
    used = [int(tr["level_used"]) for tr in placed if tr.get("level_used") is not None]
    if used:  # where the load rule carried the placed boxes
        out["levels_used"] = {str(lv): used.count(lv) for lv in sorted(set(used))}
    return out


def trial_mass_class(trial: dict) -> str | None:
    """The mass class of a trial's box (from its ``dims``; None for a trial without)."""
    dims = trial.get("dims")
    return None if dims is None else mass_class(carton_mass(dims, CELL_M))


def _mass_block(trials: list[dict], fallback: float) -> dict:
    """mass class -> figures, for the classes that have trials."""
    by_class: dict[str, list[dict]] = defaultdict(list)
    for tr in trials:
        cls = trial_mass_class(tr)
        if cls is not None:
            by_class[cls].append(tr)
    return {c: group_stats(by_class[c], fallback) for c in MASS_CLASSES if by_class[c]}


def aggregate(trials: list[dict], fallback_s: float | None = None) -> dict[str, dict[str, dict]]:
    """faces -> category -> entry (the chosen level's figures, ``speed_level``,
    ``fallback_s``, ``levels`` and ``mass``).

    A trial that ended unplaced (face unreachable even via staging, or the box lost at
    every level) counts with the time it burned plus the *fallback*: the slowest action
    time the cell did complete in this calibration (a measured figure standing in for the
    manual recovery the cell cannot time; the paper uses a fixed 100 s for its infeasible
    face).
    """
    groups: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for tr in trials:
        groups[(str(tr["face"]), str(tr["category"]), int(tr["level"]))].append(tr)
    done = [tr["total_s"] for tr in trials if tr["placed"]]
    fallback = (max(done) if done else 0.0) if fallback_s is None else float(fallback_s)
    faces: dict[str, dict[str, dict]] = {}
    for face in FACES:
        for cat in CATEGORIES:
            levels = {
                lv: group_stats(g, fallback)
                for (f, c, lv), g in groups.items()
                if (f, c) == (face, cat)
            }
            if not levels:
                continue
            # fastest on average once retries (and unfinished trials) are counted
            best = min(levels, key=lambda lv: (levels[lv]["mean"], lv))
            entry = dict(levels[best])
            entry["speed_level"] = float(best)
            entry["fallback_s"] = _r(fallback)
            entry["levels"] = {str(lv): levels[lv] for lv in sorted(levels)}
            mass = _mass_block(groups[(face, cat, best)], fallback)
            if mass:
                entry["mass"] = mass
            faces.setdefault(face, {})[cat] = entry
    return faces


def mass_classes_block() -> dict:
    """The table's ``mass_classes``: names, edges and the constants a mass comes from."""
    return {
        "names": list(MASS_CLASSES),
        "edges_kg": list(MASS_EDGES_KG),
        "cell_m": CELL_M,
        "density_kg_m3": CARTON_DENSITY,
        "clearance_m": CLEARANCE_M,
        "derivation": "tertiles of the mass of the default item stream (dims uniform 1..5 "
        "cells), step_sim/cartons.py",
    }


def build_table(trials: list[dict], source: dict, complete: bool = True) -> dict:
    """The full ``step-sim.costs/1`` document; ``scale`` is the largest mean (s).

    ``complete=False`` (``calibrate --quick``) allows faces and categories without
    trials; such a table documents a smoke run and ``TableCost`` refuses it."""
    main = [tr for tr in trials if tr.get("size_class") is None]
    low = [tr for tr in trials if tr.get("size_class") == "low"]
    faces = aggregate(main)
    missing = [f"{f}/{c}" for f in FACES for c in CATEGORIES if c not in faces.get(f, {})]
    if missing and (complete or not faces):
        raise RecordError(f"calibration has no trials for: {', '.join(missing)}")
    # the largest mean the table charges an item (a mass class's mean included)
    scale = max(
        m["mean"]
        for cats in faces.values()
        for e in cats.values()
        for m in (e, *e.get("mass", {}).values())
    )
    table = {"schema": SCHEMA, "units": "s", "scale": scale, "source": source, "faces": faces}
    if any("mass" in e for cats in faces.values() for e in cats.values()):
        table["mass_classes"] = mass_classes_block()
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

"""Beyond the paper: is there a per-placement time term in the calibration trials?

Fits, on the placed calibration trials (``assets/costs/measured_trials.json``), the
measured action time as the (face, surface, start level) cell's own mean plus linear
placement terms, and asks whether the terms predict held-out trials better than the cell
means alone:

* ``distance``: cells from the conveyor pick slot (the calibration cell's slot, from the
  cell layout) to the placed footprint's centre, the table's optional ``distance`` block;
* ``volume``: the item's volume in cells (the optional ``size_class`` block is its step
  version).

Reported: each coefficient with a 95 % bootstrap interval (resampling trials), the
residual std, and 5-fold cross-validated RMSE of the cell-means model and of the fitted
one (folds by trial, seeded). A term goes into a table only if its interval excludes 0
and it lowers the held-out error.

    python experiments/placement_cost_fit.py [--trials assets/costs/measured_trials.json]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
from common import write

from step_sim.files import read_json, write_json
from step_sim.stats import percentile_bounds, resample

TERMS = ("distance", "volume")


def features(trials: list[dict]) -> tuple[np.ndarray, np.ndarray, list[tuple]]:
    """(placement-term matrix, measured seconds, cell key per trial)."""
    from step_sim.control.grasp import place_rotation
    from step_sim.sim.layout import DEFAULT_LAYOUT as L

    slot = np.array([L.conveyor_x - L.bin_origin[0], L.slot_y(1)[0] - L.bin_origin[1]]) / L.cell_m
    X, y, keys = [], [], []
    for t in trials:
        size = np.abs(place_rotation(t["face"])) @ np.asarray(t["dims"], float)
        centre = np.asarray(t["position"][:2], float) + size[:2] / 2
        X.append([np.linalg.norm(centre - slot), float(np.prod(t["dims"]))])
        y.append(float(t["total_s"]))
        keys.append((t["face"], t["category"], t["level"]))
    return np.asarray(X), np.asarray(y), keys


def fit(X: np.ndarray, y: np.ndarray, keys: list[tuple], terms: bool = True):
    """Least squares with one intercept per cell (+ the terms): (coefficients, cell means)."""
    cells = sorted(set(keys))
    D = np.zeros((len(y), len(cells)))
    for i, k in enumerate(keys):
        D[i, cells.index(k)] = 1.0
    A = np.hstack([D, X]) if terms else D
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    return coef[len(cells) :], dict(zip(cells, coef[: len(cells)], strict=True))


def predict(X, keys, beta, means, fallback: float) -> np.ndarray:
    base = np.array([means.get(k, fallback) for k in keys])
    return base + (X @ beta if len(beta) else 0.0)


def cv_rmse(X, y, keys, terms: bool, folds: int, seed: int) -> float:
    idx = np.random.default_rng(seed).permutation(len(y))
    err = []
    for f in range(folds):
        test = idx[f::folds]
        train = np.setdiff1d(idx, test)
        beta, means = fit(X[train], y[train], [keys[i] for i in train], terms)
        pred = predict(X[test], [keys[i] for i in test], beta if terms else np.zeros(0),
                       means, float(y[train].mean()))  # fmt: skip
        err.append((pred - y[test]) ** 2)
    return float(np.sqrt(np.concatenate(err).mean()))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=Path, default=Path("assets/costs/measured_trials.json"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    args = ap.parse_args()
    trials = [t for t in read_json(args.trials, "trials file") if t.get("placed")]
    X, y, keys = features(trials)
    beta, means = fit(X, y, keys)
    resid = y - predict(X, keys, beta, means, float(y.mean()))
    boots = [fit(X[i], y[i], [keys[j] for j in i])[0] for i in resample(len(y), args.seed)]
    lo, hi = percentile_bounds(boots)
    base_cv = cv_rmse(X, y, keys, False, args.folds, args.seed)
    terms_cv = cv_rmse(X, y, keys, True, args.folds, args.seed)
    result = {
        "trials_placed": len(y),
        "cells": len(means),
        "distinct_targets": len({(tuple(t["dims"]), tuple(t["position"])) for t in trials}),
        "coefficients": {
            name: {"value": round(float(b), 4), "lo": round(float(a), 4), "hi": round(float(c), 4)}
            for name, b, a, c in zip(TERMS, beta, lo, hi, strict=True)
        },
        "residual_std_s": round(float(resid.std(ddof=len(means) + len(TERMS))), 3),
        "cv_rmse_s": {"cell_means": round(base_cv, 3), "with_terms": round(terms_cv, 3)},
        "units": {"distance": "s per cell", "volume": "s per cell of volume"},
    }
    c = result["coefficients"]
    keep = [n for n in TERMS if (c[n]["lo"] > 0 or c[n]["hi"] < 0)] if terms_cv < base_cv else []
    result["verdict"] = keep or "no term both excludes 0 and lowers the held-out error"
    lines = [
        "# Per-placement time terms fitted on the calibration trials\n",
        f"Command: `python experiments/placement_cost_fit.py --trials {args.trials}`; "
        f"{len(y)} placed trials in {len(means)} (face, surface, level) cells, "
        f"{result['distinct_targets']} distinct (box, target) pairs.\n",
        "| term | coefficient | 95 % bootstrap interval |",
        "|---|---|---|",
        *[
            f"| {n} ({result['units'][n]}) | {c[n]['value']:.4f} | [{c[n]['lo']:.4f}, "
            f"{c[n]['hi']:.4f}] |"
            for n in TERMS
        ],  # fmt: skip
        "",
        f"Residual std {result['residual_std_s']:.3f} s. {args.folds}-fold held-out RMSE: "
        f"cell means {base_cv:.3f} s, cell means + terms {terms_cv:.3f} s.\n",
        f"Verdict: {result['verdict']}.",
    ]
    write(args.out, "placement_cost_fit.md", "\n".join(lines) + "\n")
    write_json(args.out / "placement_cost_fit.json", result)


if __name__ == "__main__":
    main()

"""Preference sweeps of one checkpoint: Pareto front, hypervolume, CSV and plot.

Hypervolume (2-D) of the points (utilization, total time), maximizing utilization and
minimizing time, relative to the reference point (util 0.70, time 70) from the issue:
the area dominated by the points and dominating the reference. Utilization is a fraction
(0..1), so the unit is "fraction x time units".
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError
from step_sim.files import atomic_writer, save_figure
from step_sim.stats import BOOTSTRAP_DRAWS, Interval, bootstrap

REF_UTIL = 0.70
REF_TIME = 70.0


def pareto_mask(util: np.ndarray, time: np.ndarray) -> np.ndarray:
    """True for points no other point dominates (>= util and <= time, one strictly)."""
    util, time = np.asarray(util, float), np.asarray(time, float)
    keep = np.ones(len(util), bool)
    for i in range(len(util)):
        better = (util >= util[i]) & (time <= time[i]) & ((util > util[i]) | (time < time[i]))
        keep[i] = not better.any()
    return keep


def hypervolume(util, time, ref_util: float = REF_UTIL, ref_time: float = REF_TIME) -> float:
    """Area dominated by the points inside the reference box (0 if none beats the reference)."""
    pts = [(u, t) for u, t in zip(util, time, strict=True) if u > ref_util and t < ref_time]
    if not pts:
        return 0.0
    pts.sort(key=lambda p: -p[0])  # by util, best first
    area, best_time = 0.0, ref_time
    for i, (u, t) in enumerate(pts):
        best_time = min(best_time, t)
        next_u = pts[i + 1][0] if i + 1 < len(pts) else ref_util
        area += (u - next_u) * (ref_time - best_time)
    return float(area)


def hypervolume_interval(util, time, draws: int = BOOTSTRAP_DRAWS, seed: int = 0) -> Interval:
    """Hypervolume of the mean points with its 95 % percentile-bootstrap interval.

    ``util`` (fraction) and ``time`` are (preferences, episodes) arrays from a sweep that
    played the same episodes at every preference (common random numbers), so a resample
    draws episode indices once and uses them at every preference: the interval keeps the
    preferences' shared episode-to-episode variation, which moves the whole front."""
    u, t = np.asarray(util, float), np.asarray(time, float)
    if u.ndim != 2 or u.shape != t.shape or u.shape[1] < 1:
        raise ConfigError(f"hypervolume_interval needs two (preferences, episodes) arrays of one "
                          f"shape, got {u.shape} and {t.shape}")  # fmt: skip
    n = u.shape[1]
    lo, hi = bootstrap(
        lambda idx: hypervolume(u[:, idx].mean(1), t[:, idx].mean(1)), n, seed, draws
    )
    return Interval(hypervolume(u.mean(1), t.mean(1)), lo, hi, n)


def hypervolume_difference_interval(
    first: tuple, second: tuple, draws: int = BOOTSTRAP_DRAWS, seed: int = 0
) -> Interval:
    """HV(second) - HV(first) of two sweeps that played the same episodes (each a (util,
    time) pair of (preferences, episodes) arrays), with its 95 % percentile-bootstrap
    interval: a draw resamples the episode indices once and uses them in both sweeps, so
    the streams' shared variation cancels (a paired comparison of two policies)."""
    (ua, ta), (ub, tb) = ([np.asarray(x, float) for x in pair] for pair in (first, second))
    if not ua.shape == ta.shape == ub.shape == tb.shape or ua.ndim != 2 or ua.shape[1] < 1:
        raise ConfigError(f"hypervolume_difference_interval needs four (preferences, episodes) "
                          f"arrays of one shape, got {ua.shape}, {ta.shape}, {ub.shape}, "
                          f"{tb.shape}")  # fmt: skip

    def diff(idx) -> float:
        return hypervolume(ub[:, idx].mean(1), tb[:, idx].mean(1)) - hypervolume(
            ua[:, idx].mean(1), ta[:, idx].mean(1)
        )

    n = ua.shape[1]
    lo, hi = bootstrap(diff, n, seed, draws)
    return Interval(diff(np.arange(n)), lo, hi, n)


def sweep_preferences(n: int = 21, extra: tuple[float, ...] = ()) -> np.ndarray:
    """``n`` preferences evenly spaced on the simplex (w_space 0..1), plus the w_space values
    in ``extra`` (a denser look where the front bends), sorted, duplicates dropped."""
    if any(not 0.0 <= float(e) <= 1.0 for e in extra):
        raise ConfigError(f"extra preferences must be w_space values in [0, 1], got {extra}")
    w = np.unique(np.round(np.concatenate([np.linspace(0.0, 1.0, n), extra]), 6))
    return np.stack([w, 1 - w], 1)


def write_pareto(rows: list[dict], out_dir: str | Path, title: str = "") -> dict:
    """Write pareto.csv + pareto.png for sweep rows (w_space, util_mean, time_mean, ...).

    Returns {"hypervolume", "front" (w_space of the non-dominated rows), "points"}.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    util = np.array([r["util_mean"] for r in rows]) / 100.0
    time = np.array([r["time_mean"] for r in rows])
    front = pareto_mask(util, time)
    for r, f in zip(rows, front, strict=True):
        r["pareto"] = int(f)
    with atomic_writer(out / "pareto.csv", newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    hv = hypervolume(util, time)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(5, 4))
    ax.scatter(time, util * 100, c=[r["w_space"] for r in rows], cmap="viridis", s=18)
    order = np.argsort(time[front])
    ax.plot(time[front][order], util[front][order] * 100, "r-", lw=1, label="Pareto front")
    ax.set_xlabel("operational time (cost units)")
    ax.set_ylabel("space utilization (%)")
    ax.set_title(f"{title} HV={hv:.3f}")
    ax.legend()
    fig.tight_layout()
    save_figure(fig, out / "pareto.png", dpi=120)
    plt.close(fig)
    return {
        "hypervolume": hv,
        "front": [r["w_space"] for r in rows if r["pareto"]],
        "points": len(rows),
    }

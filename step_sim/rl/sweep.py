"""A preference sweep's Pareto files: summary rows, pareto.csv / .png, the hypervolume with
its interval and every episode (``step_sim.episodes.pareto_sweep`` plays a ``step`` spec's
sweep and writes it here, for `step-sim pareto` and the experiments)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.files import write_json
from step_sim.rl.evaluate import evaluate_network
from step_sim.rl.pareto import hypervolume_interval, write_pareto

EPISODES_FILE = "episodes.json"
"""Per sweep directory: every episode's utilization and time, by preference (the
hypervolume interval's resamples, and any later paired comparison, read them)."""


def rows_of(records: list[list[dict]], prefs: np.ndarray) -> tuple[list[dict], np.ndarray, np.ndarray]:  # fmt: skip
    """One summary row per preference of records[preference][episode], and the
    (preferences, episodes) utilization (fraction) and time of every episode."""
    from step_sim.packing.metrics import summarize

    rows = []
    for w, recs in zip(prefs, records, strict=True):
        row = {"w_space": round(float(w[0]), 4), "w_time": round(float(w[1]), 4)}
        row.update(summarize(recs))
        rows.append(row)
    util = np.array([[r["utilization"] for r in recs] for recs in records], dtype=float)
    time = np.array([[r["total_time"] for r in recs] for recs in records], dtype=float)
    return rows, util, time


def sweep_rows(
    net, env_kwargs: dict, prefs: np.ndarray, episodes: int, seed: int
) -> tuple[list[dict], np.ndarray, np.ndarray]:
    """:func:`rows_of` the greedy episodes of ``net`` on envs of ``env_kwargs`` (a live
    sweep outside a spec, as the Pareto notebook's)."""
    return rows_of(evaluate_network(net, env_kwargs, prefs, episodes, seed), prefs)


def write_sweep(records: list[list[dict]], prefs: np.ndarray, out_dir, *, checkpoint,
                buffer: int, seed: int) -> dict:  # fmt: skip
    """Write a sweep's files to ``out_dir`` (pareto.csv / .png, :data:`EPISODES_FILE`,
    hypervolume.json: the hypervolume, its interval over episodes, the checkpoint, the
    buffer, the episode count, the seed, the placement the records name and, when they
    name one, their end rule (absent: ``none-fits``, as in sweeps made before the option));
    returns what hypervolume.json holds."""
    rows, util, time = rows_of(records, prefs)
    res = write_pareto(rows, out_dir, title=f"STEP-{buffer}")
    ci = hypervolume_interval(util, time)
    env = records[0][0]["env"]
    res.update({"hypervolume_low": ci.lo, "hypervolume_high": ci.hi,
                "checkpoint": str(checkpoint), "buffer": buffer, "episodes": len(records[0]),
                "seed": seed, "placement": env["placement"],
                "reference": {"util": 0.70, "time": 70.0}})  # fmt: skip
    if "end_rule" in env:  # a record names a rule other than none-fits
        res["end_rule"] = env["end_rule"]
    write_json(Path(out_dir, EPISODES_FILE), {"w_space": prefs[:, 0].tolist(),
               "utilization": util.tolist(), "total_time": time.tolist()})  # fmt: skip
    write_json(Path(out_dir, "hypervolume.json"), res)
    return res

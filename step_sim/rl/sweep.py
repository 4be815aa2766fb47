"""Checkpoint -> preference sweep -> Pareto files (used by `step-sim pareto` and experiments)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError
from step_sim.files import write_json
from step_sim.rl.evaluate import evaluate_network
from step_sim.rl.pareto import hypervolume_interval, sweep_preferences, write_pareto

EPISODES_FILE = "episodes.json"
"""Per sweep directory: every episode's utilization and time, by preference (the
hypervolume interval's resamples, and any later paired comparison, read them)."""


def sweep_rows(
    net, env_kwargs: dict, prefs: np.ndarray, episodes: int, seed: int
) -> tuple[list[dict], np.ndarray, np.ndarray]:
    """One summary row per preference, and the (preferences, episodes) utilization (fraction)
    and time of every episode."""
    from step_sim.packing.metrics import summarize

    records = evaluate_network(net, env_kwargs, prefs, episodes, seed)
    rows = []
    for w, recs in zip(prefs, records, strict=True):
        row = {"w_space": round(float(w[0]), 4), "w_time": round(float(w[1]), 4)}
        row.update(summarize(recs))
        rows.append(row)
    util = np.array([[r["utilization"] for r in recs] for recs in records], dtype=float)
    time = np.array([[r["total_time"] for r in recs] for recs in records], dtype=float)
    return rows, util, time


def pareto_sweep(checkpoint, buffer: int, episodes: int, out_dir, points: int = 21, seed: int = 0,
                 cost_model: str = "assigned", n_ems: int | None = None,
                 placement: str | None = None, extra: tuple[float, ...] = ()) -> dict:  # fmt: skip
    from step_sim.rl.checkpoint import load_network
    from step_sim.rl.policy import DEFAULT_CHECKPOINT

    if points < 2 or episodes < 1 or buffer < 1:
        raise ConfigError(
            f"need points >= 2, episodes >= 1, buffer >= 1; got {points}, {episodes}, {buffer}"
        )
    path = Path(checkpoint) if checkpoint else DEFAULT_CHECKPOINT
    net, data = load_network(path)
    cfg = data["config"]
    env_kwargs = {
        "buffer_size": buffer,
        "n_ems": n_ems or cfg["n_ems"],
        "cost_model": cost_model,
        "faces": tuple(cfg["faces"]),
        "placement": placement or cfg.get("placement", "heuristic"),
    }
    prefs = sweep_preferences(points, extra)
    rows, util, time = sweep_rows(net, env_kwargs, prefs, episodes, seed)
    res = write_pareto(rows, out_dir, title=f"STEP-{buffer}")
    ci = hypervolume_interval(util, time)
    res.update({"hypervolume_low": ci.lo, "hypervolume_high": ci.hi,
                "checkpoint": str(path), "buffer": buffer, "episodes": episodes, "seed": seed,
                "placement": env_kwargs["placement"], "reference": {"util": 0.70, "time": 70.0}})  # fmt: skip
    write_json(Path(out_dir, EPISODES_FILE), {"w_space": prefs[:, 0].tolist(),
               "utilization": util.tolist(), "total_time": time.tolist()})  # fmt: skip
    write_json(Path(out_dir, "hypervolume.json"), res)
    return res

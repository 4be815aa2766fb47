"""Paper-style summary of episode records (Table I/II columns).

Util and its std in percent of the bin volume, Num = items placed per episode, Time and
its std = total time cost per episode (cost-model units), and the face mix: the share of
placements through each face in percent (left and right also summed, as in the paper).
Standard deviations are population (ddof=0) over episodes.
"""

from __future__ import annotations

import numpy as np

from step_sim.errors import RecordError
from step_sim.packing.faces import FACES


def summarize(records: list[dict]) -> dict:
    """Summary dict of a list of ``step-sim.episode/1`` records."""
    if not records:
        raise RecordError("cannot summarize zero episode records")
    util = np.array([r["utilization"] for r in records], dtype=float) * 100.0
    time = np.array([r["total_time"] for r in records], dtype=float)
    num = np.array([len(r["placements"]) for r in records], dtype=float)
    counts = dict.fromkeys(FACES, 0)
    for r in records:
        for p in r["placements"]:
            counts[p["face"]] += 1
    total = max(1, sum(counts.values()))
    shares = {f"{f}_pct": 100.0 * counts[f] / total for f in FACES}
    return {
        "episodes": len(records),
        "util_mean": float(util.mean()),
        "util_std": float(util.std()),
        "num": float(num.mean()),
        "time_mean": float(time.mean()),
        "time_std": float(time.std()),
        **shares,
        "left_right_pct": shares["left_pct"] + shares["right_pct"],
    }


TABLE_HEADER = (
    "| Method | Uti | Var | Num | Time | VarTime | Top % | Front % | Left+Right % | Back % |\n"
    "|---|---|---|---|---|---|---|---|---|---|"
)


def table_row(name: str, s: dict) -> str:
    """One markdown row in the paper's column order."""
    cols = [
        s["util_mean"],
        s["util_std"],
        s["num"],
        s["time_mean"],
        s["time_std"],
        s["top_pct"],
        s["front_pct"],
        s["left_right_pct"],
        s["back_pct"],
    ]
    return f"| {name} | " + " | ".join(f"{c:.2f}" for c in cols) + " |"

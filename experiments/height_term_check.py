"""Does the table's target-height term predict episode actions of a fresh seed better?

The height term (``assets/costs/measured_height.json``, ``step_sim.calibrate.height``) was
fitted on the closed-loop episodes of seeds 0 and 1. This prices the on-target actions of
other episodes (for example the seed-2 store) with the table without the term and with
it, and compares both against the measured seconds: RMSE and MAE, the mean signed error
(measured - planned) by target height, and the paired gains with 95 % bootstrap intervals
over episodes (an episode's actions share its bin and its arm's history). The term never
reaches the zero clip on these tables (its smallest addend, at z = 9, is above minus the
smallest face mean), so the residual with the term is the residual without it minus the
addend.

    python experiments/height_term_check.py experiments/results/physics_runs_seed2
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from common import markdown_table, write

from step_sim.calibrate.height import episode_records, height_rows
from step_sim.files import read_json, write_json
from step_sim.packing.costs_height import height_term
from step_sim.stats import percentile_bounds, resample

BANDS = ((0, 1), (2, 3), (4, 5), (6, 7), (8, 9))
"""Target heights (cells) grouped for the per-height rows."""


def _episode_gain(per_action: np.ndarray, ep: np.ndarray, seed: int) -> dict:
    """Mean of ``per_action`` with a 95 % interval from resampling whole episodes."""
    eps = np.unique(ep)
    sums = np.array([per_action[ep == e].sum() for e in eps])
    counts = np.array([(ep == e).sum() for e in eps])
    idx = resample(len(eps), seed)
    lo, hi = percentile_bounds(sums[idx].sum(1) / counts[idx].sum(1))
    return {"value": round(float(sums.sum() / counts.sum()), 3), "lo": round(float(lo), 3),
            "hi": round(float(hi), 3), "episodes": int(len(eps))}  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path, help="stores or rows of held-out episodes")
    ap.add_argument("--table", type=Path, default=Path("assets/costs/measured_height.json"))
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    table = read_json(args.table, "cost table")
    term = height_term(table)
    if term is None:
        raise SystemExit(f"{args.table} has no height block")
    z, plain, ep = height_rows(episode_records(args.folders), table)
    with_term = plain - (term.offset + term.per_cell * z)
    sq = _episode_gain(plain**2 - with_term**2, ep, args.seed)
    ab = _episode_gain(np.abs(plain) - np.abs(with_term), ep, args.seed)
    result = {
        "actions": int(len(z)), "episodes": int(len(np.unique(ep))),
        "term": {"offset": term.offset, "per_cell": term.per_cell},
        "rmse_s": {"table": round(float(np.sqrt((plain**2).mean())), 3),
                   "with_term": round(float(np.sqrt((with_term**2).mean())), 3)},
        "mae_s": {"table": round(float(np.abs(plain).mean()), 3),
                  "with_term": round(float(np.abs(with_term).mean()), 3)},
        "squared_error_gain_s2": sq, "abs_error_gain_s": ab, "by_height": [],
    }  # fmt: skip
    rows = []
    for lo, hi in BANDS:
        m = (z >= lo) & (z <= hi)
        if not m.any():
            continue
        band = {"z": [lo, hi], "n": int(m.sum()), "bias_table": round(float(plain[m].mean()), 3),
                "bias_with_term": round(float(with_term[m].mean()), 3)}  # fmt: skip
        result["by_height"].append(band)
        rows.append([f"{lo}-{hi}", band["n"], band["bias_table"], band["bias_with_term"]])
    cmd = " ".join(["python experiments/height_term_check.py", *sys.argv[1:]])
    text = (
        f"# The target-height term on held-out episode actions ({len(z)} actions, "
        f"{result['episodes']} episodes)\n\nCommand: `{cmd}`; term {term.offset:+.3f} s "
        f"{term.per_cell:+.3f} s per cell.\n\n"
        f"- RMSE {result['rmse_s']['table']} -> {result['rmse_s']['with_term']} s; squared "
        f"error lower by {sq['value']} s^2 [{sq['lo']}, {sq['hi']}] per action\n"
        f"- MAE {result['mae_s']['table']} -> {result['mae_s']['with_term']} s; absolute error "
        f"lower by {ab['value']} s [{ab['lo']}, {ab['hi']}] per action\n"
        "- intervals: 95 %, resampling episodes\n\n"
        + markdown_table(
            ["target z", "actions", "mean error s, table", "mean error s, + height term"], rows
        )  # fmt: skip
    )
    write(args.out, "height_term_check.md", text)
    write_json(args.out / "height_term_check.json", result)


if __name__ == "__main__":
    main()

"""The paper's real-world comparison, in physics: STEP-3 against ReorientSpace-3.

The paper's real cell (5 runs each): STEP-3 60 % utilization in 291 s, ReorientSpace-3
63 % in 404 s (28 % less time for 3 points of utilization). Here: pack_buffer3 in closed
loop, the same N episodes (paired: episode i of every row has the same item stream,
policy seed and physics seed, ``EpisodeSpec(seed=S, index=i)``) for

* ``step-measured-slot``: STEP trained on the measured table with its conveyor-slot term
  at k = 3 (``step_measured_slot_k3.pt``), planning with that table,
* ``step-measured-height-w75``: the same, continued on the table with the target-height
  term too (``step_measured_height_k3.pt``), planning with that table,
* ``step-measured``: STEP trained on the measured table (``step_measured_k5.pt``),
* ``step-assigned``: STEP trained on the paper's assigned units (``step_k5.pt``),
* ``reorient-space``, ``top-face-space``: the paper's heuristic baselines,
* ``reorient-space-contact``, ``top-face-space-contact``: the same on the STEP network's
  placement module (contact, tool-aware), as the paper's rows share one placement module
  (``--baseline reorient-space-contact`` pairs the STEP rows with it),

all others planning with the measured table. Per row: the physics row (on target per action and
placed per decision, refusals and the reject lane, lost, utilization of the grid and of the
physical bin, measured episode seconds, boxes per hour, with 95 % intervals); per STEP row the
paired differences against ReorientSpace-3: time saved in % of ReorientSpace's mean
episode time and utilization lost in points, each with a 95 % bootstrap interval over the
pairs. The goal of issue #11: >= 25 % less time at <= 3 points utilization lost.

    python experiments/real_world_table.py --episodes 20
    python experiments/real_world_table.py --episodes 20 --bin whole \
        --store experiments/results/physics_runs_whole --out experiments/results/physics_whole

Episodes come from the resumable store shared with physics_targets.py
(``physics_store.py``): missing ones are played first (``--play 0``: tabulate only).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import physics_store as store
from common import markdown_table, write

from step_sim.bins import BINS
from step_sim.files import check_writable_dir, write_json
from step_sim.packing import write_record
from step_sim.stats import bootstrap_mean, percentile_bounds, resample

ROWS = {**{name: name for name in store.ROWS if name != "step"}, "step-assigned": "step"}
"""Row name -> row of the shared episode store (physics_store.ROWS: policy, checkpoint,
preference): every store row by its own name, but the assigned-cost STEP row ``step``,
which the tables call ``step-assigned``."""
BASELINE = "reorient-space"
PAPER = {"step": (60.0, 291.0), "reorient-space": (63.0, 404.0)}
"""The paper's real-cell rows: (utilization %, seconds per run)."""


def paired(step: list[dict], base: list[dict], seed: int) -> dict:
    """Time saved (% of the baseline's mean) and utilization lost (points), paired on the
    episodes both rows have (the store may hold more of one row than of the other)."""
    common = {r["sim"]["episode"] for r in step} & {r["sim"]["episode"] for r in base}
    step = sorted(
        (r for r in step if r["sim"]["episode"] in common), key=lambda r: r["sim"]["episode"]
    )
    base = sorted(
        (r for r in base if r["sim"]["episode"] in common), key=lambda r: r["sim"]["episode"]
    )
    return paired_in_order(step, base, seed)


def paired_in_order(step: list[dict], base: list[dict], seed: int) -> dict:
    """:func:`paired` on records already paired by position (``step[i]`` with ``base[i]``)."""
    t_s = np.array([r["total_time"] for r in step])
    t_b = np.array([r["total_time"] for r in base])
    u_s = 100 * np.array([r["utilization"] for r in step])
    u_b = 100 * np.array([r["utilization"] for r in base])
    lost = bootstrap_mean(u_b - u_s, seed)
    return {"time_saved_pct": time_saved(t_s, t_b, seed), "util_lost_pts": lost.to_json(2)}


def time_saved(t_new: np.ndarray, t_base: np.ndarray, seed: int) -> dict:
    """``1 - mean(t_new) / mean(t_base)`` in %, paired episodes, with the percentile interval
    of the same ratio over bootstrap resamples of the pairs."""
    idx = resample(len(t_new), seed)
    lo, hi = percentile_bounds(100 * (1 - t_new[idx].mean(1) / t_base[idx].mean(1)))
    point = 100 * (1 - t_new.mean() / t_base.mean())
    return {
        "value": round(float(point), 2),
        "lo": round(lo, 2),
        "hi": round(hi, 2),
        "n": len(t_new),
    }


def main() -> None:
    from step_sim.bridge.metrics import physics_row

    ap = store.parser(__doc__, ROWS)
    ap.add_argument("--baseline", default=BASELINE, choices=sorted(ROWS),
                    help="the ReorientSpace-3 row the STEP rows are paired with")  # fmt: skip
    args = ap.parse_args()
    baseline = args.baseline
    rows = [r.strip() for r in args.rows.split(",") if r.strip()]
    check_writable_dir(args.out, "--out")
    results = {}
    for name in rows:
        row = ROWS[name]
        ckpt = store.ROWS[row][1]
        if ckpt is not None and not Path(ckpt).exists():
            print(f"{name}: {ckpt} is not there yet; row skipped", file=sys.stderr)
            continue
        if args.play:
            store.play_missing(
                args.store,
                row,
                args.episodes,
                args.seed,
                args.workers,
                bin=args.bin,
                creep=args.creep,
            )
        recs = store.load(args.store, row, args.episodes)
        if not recs:
            continue
        res = physics_row(recs, seed=args.seed)
        res["episode_s"] = bootstrap_mean([r["total_time"] for r in recs], args.seed).to_json(2)
        results[name] = {"row": res, "records": recs}
        write_record(
            args.out / "real_world" / f"{name}.json", recs
        )  # grid_vs_physics.py reads them
    table_rows = []
    for name, res in results.items():
        row = res["row"]
        vs = paired(res["records"], results[baseline]["records"], args.seed) if (
            name.startswith("step") and baseline in results) else None  # fmt: skip
        res["vs_reorient_space"] = vs
        if vs:
            res["baseline"] = baseline

        def iv(d, f=".1f"):
            return f"{d['value']:{f}} [{d['lo']:{f}}, {d['hi']:{f}}]"

        table_rows.append([
            name, row["episodes"], row["decisions"], row["actions"], iv(row["on_target_pct"]),
            iv(row["placed_per_decision_pct"]), iv(row["refused_per_decision_pct"]),
            iv(row["lane_pct"]), iv(row["lost_pct"]), iv(row["util_on_target_pct"]),
            iv(row["util_of_bin_pct"]), iv(row["episode_s"]), iv(row["boxes_per_hour"], ".0f"),
            iv(vs["time_saved_pct"]) if vs else "-", iv(vs["util_lost_pts"]) if vs else "-",
        ])  # fmt: skip
    header = ["row", "episodes", "decisions", "actions", "on target / action %",
              "placed / decision %", "refused / decision %", "diverted + filtered / box %",
              "lost %", "util of grid %", "util of bin %", "measured s / episode", "boxes / h",
              f"time saved vs {baseline} %", f"util lost vs {baseline} pts"]  # fmt: skip
    paper = (f"Paper (real cell, 5 runs each): STEP-3 {PAPER['step'][0]:.0f} % in "
             f"{PAPER['step'][1]:.0f} s, ReorientSpace-3 {PAPER['reorient-space'][0]:.0f} % in "
             f"{PAPER['reorient-space'][1]:.0f} s (28 % less time for 3 points).")  # fmt: skip
    cmd = " ".join(["python experiments/real_world_table.py", *sys.argv[1:]])
    prefs = ", ".join(
        f"{n} {list(store.ROWS[ROWS[n]][2])}" for n in results if n.startswith("step")
    )
    tables = ", ".join(f"{n}: `{store.ROW_TABLES[ROWS[n]]}`" for n in results
                       if ROWS[n] in store.ROW_TABLES)  # fmt: skip
    grid = BINS[args.bin]
    text = (f"# Real-world comparison in physics (pack_buffer3, {args.bin} bin "
            f"{'x'.join(map(str, grid.size))}, {args.episodes} paired episodes, "
            f"seed {args.seed})\n\n{paper}\n\nCommand: `{cmd}`; planning table `{store.TABLE}` "
            f"({tables}); "
            f"STEP preferences {prefs}; intervals 95 % (Wilson for rates, bootstrap over "
            "episodes / pairs for means).\n\n" + markdown_table(header, table_rows))  # fmt: skip
    write(args.out, "real_world_table.md", text)
    write_json(args.out / "real_world_table.json",
               {n: {k: v for k, v in r.items() if k != "records"} for n, r in results.items()})  # fmt: skip


if __name__ == "__main__":
    main()

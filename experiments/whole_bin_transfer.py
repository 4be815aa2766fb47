"""Whether the shipped STEP network transfers to the whole-bin grid (issue 34): its fronts
at k = 1 / 3 / 5 beside the heuristics', on the paper's 10 x 10 x 10 grid and on the whole
bin's 11 x 14 x 10 (``step_sim.bins``), from the same item streams.

The network (``step_k5.pt``) reads EMS corners and item sizes in cells over a fixed scale
(``ModelConfig.coord_scale``), so the wider grid shows it coordinates it never saw in
training (y up to 14). It transfers if it keeps its place against the heuristics: a
front point that dominates each heuristic row (util >= and time <=) on the paper grid
should do so on the whole bin too. Episodes end by the paper's rule (``head-fits-nowhere``,
``results/end_rule.md``). Hypervolume: reference util 0.70 and time 70 on the paper grid;
on the whole bin time 70 x 1540 / 1000 (times grow with the items a bin holds), so the two
areas are comparable in shape, not in value.

Writes ``whole_bin_transfer.md`` and ``.json``."""

from __future__ import annotations

import numpy as np
from common import (
    CHECKPOINTS,
    HV_PREFERENCES,
    markdown_table,
    parser,
    run_policy,
    run_step_prefs,
    write,
)

from step_sim.bins import BINS
from step_sim.files import write_json
from step_sim.rl.pareto import REF_TIME, REF_UTIL, hypervolume
from step_sim.stats import bootstrap_mean

HEURISTICS = {
    "TopFaceSpace": ("top-face-space", ("top",)),
    "ReorientSpace": ("reorient-space", ("top", "front", "left")),
    "ReorientTime": ("reorient-time", ("top", "front", "left")),
}
"""Row label -> (registry policy, the faces its env offers), as ``main_table.py``'s rows."""
RULE = "head-fits-nowhere"


def ref_time(bin_name: str) -> float:
    """The hypervolume's time reference on a bin: REF_TIME scaled by its cells."""
    return REF_TIME * BINS[bin_name].cells / BINS["paper"].cells


def point(recs: list[dict], seed: int) -> dict:
    """Mean util (%) and time of a row's episodes as [mean, lo, hi] (95 % bootstrap)."""
    out = {"n": len(recs), "items": float(np.mean([len(r["placements"]) for r in recs]))}
    for key, vals in (("util", [100 * r["utilization"] for r in recs]),
                      ("time", [r["total_time"] for r in recs])):  # fmt: skip
        iv = bootstrap_mean(vals, seed)
        out[key] = [round(iv.value, 3), round(iv.lo, 3), round(iv.hi, 3)]
    return out


def dominating(front: list[dict], row: dict) -> str:
    """The STEP point (w_space) with the largest util margin among those with util >= and
    time <= the row's means, or '-'."""
    best = None
    for p in front:
        if p["util"][0] >= row["util"][0] and p["time"][0] <= row["time"][0]:
            if best is None or p["util"][0] > best["util"][0]:
                best = p
    return "-" if best is None else f"w {best['w_space']:.2f}"


def main() -> None:
    p = parser(__doc__, episodes=30)
    p.add_argument("--checkpoint", default=str(CHECKPOINTS / "step_k5.pt"))
    p.add_argument("--buffers", default="1,3,5")
    p.add_argument("--bins", default="paper,whole")
    args = p.parse_args()
    prefs = [(w, 1.0 - w) for w in HV_PREFERENCES]
    out, rows = {}, []
    for bin_name in args.bins.split(","):
        for k in [int(b) for b in args.buffers.split(",")]:
            sweep = run_step_prefs(args.checkpoint, k, prefs, args.episodes, args.seed,
                                   end_rule=RULE, bin=bin_name)  # fmt: skip
            front = [
                point(recs, args.seed) | {"w_space": w}
                for (w, _), recs in zip(prefs, sweep, strict=True)
            ]
            hv = hypervolume([f["util"][0] / 100 for f in front], [f["time"][0] for f in front],
                             REF_UTIL, ref_time(bin_name))  # fmt: skip
            entry = {"step": front, "hypervolume": hv, "heuristics": {}}
            rows.append([bin_name, k, "STEP front", f"{hv:.3f}", "-", "-", "-", "-"])
            for label, (policy, faces) in HEURISTICS.items():
                recs = run_policy(policy, k, (0.5, 0.5), args.episodes, args.seed, faces=faces,
                                  end_rule=RULE, bin=bin_name)  # fmt: skip
                row = point(recs, args.seed)
                row["dominated_by"] = dominating(front, row)
                entry["heuristics"][label] = row
                u, t = row["util"], row["time"]
                rows.append([bin_name, k, f"{label}-{k}", "-",
                             f"{u[0]:.1f} [{u[1]:.1f}, {u[2]:.1f}]",
                             f"{t[0]:.1f} [{t[1]:.1f}, {t[2]:.1f}]", f"{row['items']:.1f}",
                             row["dominated_by"]])  # fmt: skip
            for f in front:
                u, t = f["util"], f["time"]
                rows.append([bin_name, k, f"STEP w {f['w_space']:.2f}", "-",
                             f"{u[0]:.1f} [{u[1]:.1f}, {u[2]:.1f}]",
                             f"{t[0]:.1f} [{t[1]:.1f}, {t[2]:.1f}]", f"{f['items']:.1f}",
                             "-"])  # fmt: skip
            out[f"{bin_name}_k{k}"] = entry
    write_json(args.out / "whole_bin_transfer.json",
               {"checkpoint": args.checkpoint, "episodes": args.episodes, "seed": args.seed,
                "end_rule": RULE, "results": out})  # fmt: skip
    text = (
        f"# STEP on the whole bin: transfer of `{args.checkpoint}` ({args.episodes} episodes "
        f"per row, seed {args.seed}, end rule {RULE})\n\n"
        "Per bin and buffer: the hypervolume of STEP's front (11 preferences; reference util "
        "0.70, time 70 on the paper grid, 70 x 1540 / 1000 on the whole bin), then the "
        "heuristics' rows with the STEP point that dominates each (util >= and time <= its "
        "means; '-' none), then STEP's points. Util and time: mean [95 % bootstrap interval].\n\n"
        + markdown_table(
            ["bin", "k", "row", "hypervolume", "util %", "time", "items", "dominated by STEP"], rows
        )  # fmt: skip
    )
    write(args.out, "whole_bin_transfer.md", text)


if __name__ == "__main__":
    main()

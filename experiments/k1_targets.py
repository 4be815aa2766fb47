"""The learned k = 1 baselines against the paper's rows, with 95 % intervals (issue #12).

Each baseline row (TopFaceSpace-1, ReorientSpace-1, ReorientTime-1) runs on the shipped
CEM-tuned linear placements (`cem`, `assets/checkpoints/placement_cem.json`, and
`cem-fits`, `placement_cem_fits.json`, which adds the `fits` feature; both tuned on
top-face-space episodes) and on the shipped GOPT-like network (`learned`,
`learned-contactkey`), on the item streams of
`step-sim evaluate --seed S`, assigned costs. The CEM never saw these streams: it trains
and validates on its own seed sequences. With `--step`, STEP at w = 0.95 and k = 1, 3, 5:
`step_k5.pt` on its training placement (`contact`) and on `cem`, `step_cemfits_k1.pt` on
`cem-fits`. Intervals: bootstrap
over episodes. Episodes end by `--end-rule` (default `head-fits-nowhere`, the rule whose
episode ends match the paper's; at k = 1 it ends every episode where `none-fits` does, the
buffer's one item being its head). Writes `k1_targets.md` and `.json` under `none-fits`,
`k1_targets_head.md` and `.json` under `head-fits-nowhere` (`learner_targets.py` reads
them: seed 0 in `results/`, seed S from `--out results/k1_targets[_head]_seedS`).

    .venv/bin/python experiments/k1_targets.py [--episodes 100] [--seed 0] [--step] [--end-rule R]
"""

from __future__ import annotations

import json
import time

import numpy as np
from common import (
    CHECKPOINTS,
    PAPER_STEP,
    W_PAPER,
    add_end_rule,
    interval,
    markdown_table,
    parser,
    rule_note,
    rule_suffix,
    run_policy,
    run_step,
    with_interval,
    write,
)

from step_sim.packing.preference import DEFAULT_PREFERENCE

PAPER = {
    "TopFaceSpace-1": (75.59, 57.87, "top-face-space", 1),
    "ReorientSpace-1": (84.05, 96.60, "reorient-space", 1),
    "ReorientTime-1": (75.98, 36.08, "reorient-time", 1),
}
PLACEMENTS = ("cem", "cem-fits", "learned", "learned-contactkey")
STEP_ROWS = (("step_k5.pt", "contact"), ("step_k5.pt", "cem"), ("step_cemfits_k1.pt", "cem-fits"))
"""``--step``: (checkpoint, placement) pairs; each checkpoint's training placement, and the
shipped contact-trained network on ``cem``."""


def describe(records, seconds) -> dict:
    return {"util": interval([100 * r["utilization"] for r in records]),
            "time": interval([r["total_time"] for r in records]),
            "items": round(float(np.mean([len(r["placements"]) for r in records])), 2),
            "s_per_episode": round(seconds / len(records), 3)}  # fmt: skip


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--step", action="store_true", help="also STEP at k = 1, 3, 5 (w = 0.95)")
    add_end_rule(p)
    args = p.parse_args()
    rule = args.end_rule
    out: dict = {"episodes": args.episodes, "seed": args.seed, "baselines": {}, "step": {}}
    if rule_suffix(rule):  # absent: none-fits, as in the tables made before the option
        out["end_rule"] = rule
    for label, (_, _, policy, k) in PAPER.items():
        for placement in PLACEMENTS:
            t = time.perf_counter()
            # the env offers the policy's own faces
            recs = run_policy(policy, k, DEFAULT_PREFERENCE, args.episodes, args.seed,
                              faces=None, placement=placement, end_rule=rule)  # fmt: skip
            out["baselines"][f"{label}|{placement}"] = describe(recs, time.perf_counter() - t)
            print(label, placement, out["baselines"][f"{label}|{placement}"], flush=True)
    if args.step:
        for k in (1, 3, 5):
            for checkpoint, placement in STEP_ROWS:
                t = time.perf_counter()
                recs = run_step(CHECKPOINTS / checkpoint, k, W_PAPER, args.episodes, args.seed,
                                placement=placement, end_rule=rule)  # fmt: skip
                key = f"{k}|{checkpoint}|{placement}"
                out["step"][key] = describe(recs, time.perf_counter() - t)
                print("STEP", key, out["step"][key], flush=True)
    rows = []
    for label, (u, tm, _, _) in PAPER.items():
        for placement in PLACEMENTS:
            d = out["baselines"][f"{label}|{placement}"]
            gap = u - d["util"]["mean"]
            rows.append([label, placement, with_interval(d["util"]), with_interval(d["time"]), d["items"],
                         f"{u:.2f} / {tm:.2f}", f"{gap:+.2f}", "yes" if gap <= 2 else "no"])  # fmt: skip
    for key, d in out["step"].items():
        k, checkpoint, placement = key.split("|")
        u, tm = PAPER_STEP[int(k)]
        dominates = d["util"]["mean"] >= u and d["time"]["mean"] <= tm
        rows.append([f"STEP-{k} (w 0.95, `{checkpoint}`)", placement, with_interval(d["util"]), with_interval(d["time"]),
                     d["items"], f"{u:.2f} / {tm:.2f}", f"{u - d['util']['mean']:+.2f}",
                     "dominates" if dominates else "no"])  # fmt: skip
    cols = ["row", "placement", "util % [95 %]", "time [95 %]", "items", "paper util / time",
            "paper - ours (util)", "within 2 points"]  # fmt: skip
    text = (
        f"# The k = 1 baselines and STEP rows on the CEM-tuned placement ({args.episodes} "
        f"episodes, seed {args.seed}{rule_note(rule, f', end rule {rule}')})\n\n"
        "Generated by `experiments/k1_targets.py`; assigned costs; intervals 95 % (bootstrap "
        "over episodes). `cem`, `cem-fits`: the linear afterstate placement whose "
        "weights the cross-entropy method learned on top-face-space episodes, without and "
        "with the `fits` feature (`step-sim train --config placement-cem`, "
        "`step_sim/packing/placement_cem.py`); `learned`: the GOPT-like network "
        "`gopt_placement.pt`. The last column of a STEP row says whether its mean "
        "dominates the paper's row.\n\n" + markdown_table(cols, rows)
    )
    name = f"k1_targets{rule_suffix(rule)}"
    write(args.out, f"{name}.md", text)
    write(args.out, f"{name}.json", json.dumps(out, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""Which end rule reproduces the paper: the episode ends of heuristics and STEP under both.

The paper's project page publishes its fronts with per-preference means (the STEP site's
``static/data/{15,35,55}_pareto_agg.csv``, column ``num_mean`` among them; the figures
below are as issue 35 quotes them): at w_time = 1 its policy places 30.2 / 29.8 / 30.0
items at k = 1 / 3 / 5 (78.1 / 79.5 / 80.8 %, time 38.9 / 34.0 / 31.9), at w_space = 1
31.5 / 34.4 / 35.2 items (81.7 / 87.8 / 89.9 %); its buffer-generalization table gives
STEP-k at w = (0.95, 0.05) (``common.PAPER_STEP``).

Each row here plays the same episodes (root seed ``--seed``, ``--episodes`` each) under
``none-fits`` (nothing in the buffer fits: the env as it was) and ``head-fits-nowhere``
(the oldest buffer item fits nowhere: the bin is closed), and reports placed items,
utilization and time with 95 % bootstrap intervals: the min-time greedy
(``reorient-time``) and ``reorient-space`` on the ``cem-fits`` placement, and the shipped
``step_moppo_k1.pt`` at w_space 0, 0.95 and 1.

    python experiments/end_rule.py [--episodes 100] [--seed 0]
"""

from __future__ import annotations

import json

import numpy as np
from common import CHECKPOINTS, PAPER_STEP, interval, parser, run_policy, run_step_prefs, write

RULES = ("none-fits", "head-fits-nowhere")
BUFFERS = (1, 3, 5)
HEURISTICS = ("reorient-time", "reorient-space")
HEURISTIC_PLACEMENT = "cem-fits"
CHECKPOINT = CHECKPOINTS / "step_moppo_k1.pt"
STEP_W_SPACE = (0.0, 0.95, 1.0)
PAPER_TIME_END = {1: (30.2, 78.1, 38.9), 3: (29.8, 79.5, 34.0), 5: (30.0, 80.8, 31.9)}
"""k -> (items, util %, time) of the paper's policy at w_time = 1."""
PAPER_SPACE_END = {1: (31.5, 81.7), 3: (34.4, 87.8), 5: (35.2, 89.9)}
"""k -> (items, util %) of the paper's policy at w_space = 1."""


def row(records: list[dict]) -> dict:
    """Items, utilization (%) and time of a row's episodes, each with its interval."""
    return {
        "items": interval([len(r["placements"]) for r in records]),
        "util": interval([100 * float(r["utilization"]) for r in records]),
        "time": interval([float(r["total_time"]) for r in records]),
    }


def text(iv: dict) -> str:
    return f"{iv['mean']:.1f} [{iv['lo']:.1f}, {iv['hi']:.1f}]"


def main() -> None:
    args = parser(__doc__).parse_args()
    out: dict = {"seed": args.seed, "episodes": args.episodes, "rows": []}
    for k in BUFFERS:
        for name in HEURISTICS:
            for rule in RULES:
                recs = run_policy(name, k, (0.5, 0.5), args.episodes, args.seed,
                                  placement=HEURISTIC_PLACEMENT, end_rule=rule)  # fmt: skip
                out["rows"].append({"k": k, "policy": name, "w_space": None, "rule": rule,
                                    **row(recs)})  # fmt: skip
        prefs = np.array([(w, 1.0 - w) for w in STEP_W_SPACE])
        for rule in RULES:
            by_pref = run_step_prefs(CHECKPOINT, k, prefs, args.episodes, args.seed, end_rule=rule)
            for w, recs in zip(STEP_W_SPACE, by_pref, strict=True):
                out["rows"].append({"k": k, "policy": "step", "w_space": w, "rule": rule,
                                    **row(recs)})  # fmt: skip
        print(f"k = {k} done", flush=True)
    write(args.out, "end_rule.json", json.dumps(out, indent=1) + "\n")
    write(args.out, "end_rule.md", table(out))


def table(out: dict) -> str:
    lines = [
        "# End rules against the paper's episode ends",
        "",
        f"{out['episodes']} episodes per row, root seed {out['seed']} "
        "(`python experiments/end_rule.py`); every rule plays the same item streams. "
        "Mean [95 % bootstrap interval]. The paper's rows as its project page and tables "
        "give them (module docstring).",
        "",
        "| k | policy | w_space | end rule | items | util % | time |",
        "|---|---|---|---|---|---|---|",
    ]
    for k in BUFFERS:
        items, util, time = PAPER_TIME_END[k]
        lines.append(f"| {k} | paper STEP | 0 | (paper) | {items} | {util} | {time} |")
        for r in out["rows"]:
            if r["k"] == k:
                w = "-" if r["w_space"] is None else f"{r['w_space']:g}"
                lines.append(
                    f"| {k} | {r['policy']} | {w} | {r['rule']} | {text(r['items'])} "
                    f"| {text(r['util'])} | {text(r['time'])} |"
                )
        ps_items, ps_util = PAPER_SPACE_END[k]
        pu, pt = PAPER_STEP[k]
        lines.append(f"| {k} | paper STEP | 0.95 | (paper) | - | {pu} | {pt} |")
        lines.append(f"| {k} | paper STEP | 1 | (paper) | {ps_items} | {ps_util} | - |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()

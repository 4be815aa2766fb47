"""Hypervolumes under the head-fits-nowhere end rule: the shipped STEP and a fine-tune.

Each checkpoint plays the sweep of ``pareto.sweep_preferences(21, SWEEP_EXTRA_W)`` (27
preferences) on ``--episodes`` episodes of evaluation root seeds 0 and 2, at k = 1 / 3 /
5, under ``head-fits-nowhere`` (and, for the start checkpoint, ``none-fits`` beside it):
the hypervolume (reference util 0.70, time 70) with its 95 % episode-bootstrap interval,
and each candidate's paired difference against the start. Issue 35's targets under the
rule that reproduces the paper: >= 3.7 / 6.0 / 7.1 at k = 1 / 3 / 5 on both seeds.

    python experiments/end_rule_fronts.py --candidate assets/checkpoints/X.pt [--episodes 100]
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from common import CHECKPOINTS, SWEEP_EXTRA_W, parser, run_step_prefs, shown, write

START = CHECKPOINTS / "step_moppo_k1.pt"
SEEDS = (0, 2)
BUFFERS = (1, 3, 5)
TARGETS = {1: 3.7, 3: 6.0, 5: 7.1}


def sweep(checkpoint: Path, k: int, episodes: int, seed: int, rule: str):
    """(util, time) (preferences, episodes) arrays of one sweep."""
    from step_sim.rl.pareto import sweep_preferences

    prefs = sweep_preferences(21, SWEEP_EXTRA_W)
    recs = run_step_prefs(checkpoint, k, prefs, episodes, seed, end_rule=rule)
    util = np.array([[float(r["utilization"]) for r in row] for row in recs])
    time = np.array([[float(r["total_time"]) for r in row] for row in recs])
    return util, time


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--candidate", type=Path, action="append", default=[])
    p.add_argument("--eval-seed", type=int, action="append", default=None,
                   help="evaluation root seeds (default: 0 and 2); one seed writes its own files")  # fmt: skip
    args = p.parse_args()
    seeds = tuple(args.eval_seed or SEEDS)
    suffix = "" if seeds == SEEDS else "_s" + "_".join(map(str, seeds))
    from step_sim.rl.pareto import hypervolume_difference_interval, hypervolume_interval

    rows = []
    for k in BUFFERS:
        for seed in seeds:
            start = sweep(START, k, args.episodes, seed, "head-fits-nowhere")
            plain = sweep(START, k, args.episodes, seed, "none-fits")
            for name, ckpt, s in (("start, none-fits", START, plain), ("start", START, start)):
                iv = hypervolume_interval(*s)
                rows.append({"k": k, "seed": seed, "checkpoint": shown(ckpt), "row": name,
                             "hv": iv.to_json(3), "diff": None})  # fmt: skip
            for cand in args.candidate:
                c = sweep(cand, k, args.episodes, seed, "head-fits-nowhere")
                rows.append({
                    "k": k, "seed": seed, "checkpoint": shown(cand), "row": cand.stem,
                    "hv": hypervolume_interval(*c).to_json(3),
                    "diff": hypervolume_difference_interval(start, c).to_json(3),
                })  # fmt: skip
            print(f"k = {k}, seed {seed} done", flush=True)
    out = {"episodes": args.episodes, "seeds": list(seeds), "rows": rows}
    write(args.out, f"end_rule_fronts{suffix}.json", json.dumps(out, indent=1) + "\n")
    write(args.out, f"end_rule_fronts{suffix}.md", table(out))


def text(iv: dict) -> str:
    return f"{iv['value']:.2f} [{iv['lo']:.2f}, {iv['hi']:.2f}]"


def table(out: dict) -> str:
    lines = [
        "# Hypervolumes under head-fits-nowhere",
        "",
        f"27 preferences x {out['episodes']} episodes per sweep, evaluation root seeds "
        f"{' and '.join(map(str, out['seeds']))} (`python experiments/end_rule_fronts.py`); "
        "hypervolume (util 0.70, time 70) [95 % episode bootstrap]; a candidate's paired "
        "difference against the start under the same rule. Rows under head-fits-nowhere "
        "unless named.",
        "",
        "| k | seed | target | row | hypervolume | difference vs start |",
        "|---|---|---|---|---|---|",
    ]
    for r in out["rows"]:
        diff = "-" if r["diff"] is None else text(r["diff"])
        lines.append(f"| {r['k']} | {r['seed']} | {TARGETS[r['k']]} | {r['row']} "
                     f"| {text(r['hv'])} | {diff} |")  # fmt: skip
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    main()

"""Issue #12's targets table, with intervals, assembled from results already on disk.

Reads, for one network's sweeps under one end rule (``pareto_fronts.py --checkpoint C
--placement P --seed S --end-rule R``, folders ``pareto_<P>[_head][_s<S>]_k<K>/`` under
``--fronts``; ``--end-rule``, default ``head-fits-nowhere``, the rule whose episode ends
match the paper's, picks the folders and is checked against each sweep's
``hypervolume.json``):

* the hypervolume of each front with its 95 % bootstrap interval (``hypervolume.json``),
  and of the seeds' episodes pooled;
* the point dominating each paper STEP-k row, or the fastest point with the row's util;
* whether time falls as w_time rises: the largest rise between neighbouring preferences
  and its paired 95 % interval over the same episodes (``episodes.json``);

and the k = 1 baselines of ``k1_targets.py`` (``k1_targets[_head].json`` per seed), and,
where present, the clairvoyant beam search's reference (``oracle_front.py``,
``oracle_front_k<K>[_head][_s<S>].json``), each under the same rule. No episode is played
here.

    python experiments/learner_targets.py --fronts experiments/results/step_moppo_head_k3_fronts \\
        --placement cem-fits --seeds 0,2

Writes ``learner_targets_head.md`` and ``.json`` under ``--out`` (``head-fits-nowhere``),
``learner_targets.md`` and ``.json`` with ``--end-rule none-fits``.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from common import (
    PAPER_STEP,
    RESULTS,
    add_end_rule,
    dominating_row,
    markdown_table,
    normal_interval,
    parser,
    read_sweep,
    rule_note,
    rule_suffix,
    shown,
    sweep_suffix,
    write,
)

from step_sim.files import write_json
from step_sim.rl.pareto import hypervolume_interval
from step_sim.stats import bootstrap_mean

HV_TARGET = {1: 3.7, 3: 6.0, 5: 7.1}
"""Issue #12: hypervolume targets (reference util 0.70, time 70) on an unused seed."""
PAPER_HV = {1: 3.6, 3: 5.8, 5: 7.0}
"""The paper's fronts' hypervolumes, read off its Pareto figure (issue #12)."""
PAPER_K1 = {"TopFaceSpace-1": 75.59, "ReorientSpace-1": 84.05, "ReorientTime-1": 75.98}
"""The paper's comparison table, utilization % (``k1_targets.PAPER`` has the full rows)."""
BASELINE_GAP = 2.0
"""Issue #12: a learned k = 1 baseline within this many points of the paper's row."""


def paper_row(rows: list[dict], k: int) -> tuple[bool, str]:
    """(dominated, text): the dominating point with the largest util margin, else the
    fastest point with at least the row's util and how far its time is over."""
    pu, pt = PAPER_STEP[k]
    util = np.array([float(r["util_mean"]) for r in rows])
    time = np.array([float(r["time_mean"]) for r in rows])

    def point(r: dict) -> str:
        n = int(r["episodes"])
        return (f"w {float(r['w_space']):g}: "
                f"{normal_interval(float(r['util_mean']), float(r['util_std']), n)} / "
                f"{normal_interval(float(r['time_mean']), float(r['time_std']), n)}")  # fmt: skip

    dom = dominating_row(rows, pu, pt)
    if dom is not None:
        return True, point(dom)
    reach = np.flatnonzero(util >= pu)
    if not len(reach):
        return False, f"no point reaches util {pu} (best {util.max():.2f})"
    i = int(reach[np.argmin(time[reach])])
    return False, f"{point(rows[i])} (time over by {time[i] - pt:.2f})"


def time_rise(sweep: dict) -> str:
    """The largest time increase from one preference to the next higher w_time, with its
    paired interval over the sweep's episodes (unpaired normal one if they were not kept)."""
    rows = sorted(sweep["rows"], key=lambda r: -float(r["w_space"]))  # w_time rising
    time = np.array([float(r["time_mean"]) for r in rows])
    i = int(np.argmax(np.diff(time)))
    rise = float(time[i + 1] - time[i])
    a, b = float(rows[i]["w_space"]), float(rows[i + 1]["w_space"])
    eps = sweep["episodes"]
    if eps is not None:
        w = [round(x, 4) for x in eps["w_space"]]
        t = np.array(eps["total_time"])
        d = t[w.index(round(b, 4))] - t[w.index(round(a, 4))]
        iv = bootstrap_mean(d)
        return f"{rise:+.2f} [{iv.lo:+.2f}, {iv.hi:+.2f}] (w_space {a:g} to {b:g}, paired)"
    sd = np.hypot(float(rows[i]["time_std"]), float(rows[i + 1]["time_std"]))
    h = 1.96 * sd / np.sqrt(int(rows[i]["episodes"]))
    return f"{rise:+.2f} [{rise - h:+.2f}, {rise + h:+.2f}] (w_space {a:g} to {b:g}, unpaired)"


def pooled_hypervolume(sweeps: list[dict]):
    """The hypervolume of the sweeps' episodes pooled (their seeds' streams together, same
    preferences), with its interval; None unless every sweep kept its episodes and there
    are at least two."""
    eps = [sw["episodes"] for sw in sweeps]
    if len(eps) < 2 or any(e is None for e in eps) or any(e["w_space"] != eps[0]["w_space"]
                                                          for e in eps):  # fmt: skip
        return None
    util = np.concatenate([np.array(e["utilization"]) for e in eps], axis=1)
    time = np.concatenate([np.array(e["total_time"]) for e in eps], axis=1)
    return hypervolume_interval(util, time)


def baselines(path: Path, placement: str) -> dict[str, dict]:
    data = json.loads(path.read_text())["baselines"]
    return {name: data[f"{name}|{placement}"]["util"] for name in PAPER_K1}


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--fronts", type=Path, default=RESULTS / "step_margin_k1_fronts")
    p.add_argument("--placement", default="cem-fits")
    p.add_argument("--seeds", default="0,2")
    p.add_argument("--buffers", default="1,3,5")
    add_end_rule(p)
    args = p.parse_args()
    rule, rs = args.end_rule, rule_suffix(args.end_rule)
    seeds = [int(s) for s in args.seeds.split(",")]
    ks = [int(k) for k in args.buffers.split(",")]
    hv_rows, row_rows, mono_rows, out = [], [], [], {"fronts": shown(args.fronts), "cells": []}
    if rs:  # absent: none-fits, as in the table made before the option
        out["end_rule"] = rule
    for k in ks:
        sweeps = []
        for s in seeds:
            sw = read_sweep(args.fronts / f"pareto{sweep_suffix(args.placement, s, rule)}_k{k}",
                            end_rule=rule)  # fmt: skip
            sweeps.append(sw)
            hv = sw["hv"]
            lo, hi = hv.get("hypervolume_low"), hv.get("hypervolume_high")
            text = f"{hv['hypervolume']:.2f}" + (f" [{lo:.2f}, {hi:.2f}]" if lo is not None else "")
            met = hv["hypervolume"] >= HV_TARGET[k]
            hv_rows.append([f"k = {k}", s, text, HV_TARGET[k], PAPER_HV[k], "yes" if met else "no"])
            dom, where = paper_row(sw["rows"], k)
            pu, pt = PAPER_STEP[k]
            row_rows.append([f"STEP-{k}", s, f"{pu} / {pt}", "yes" if dom else "no", where])
            mono_rows.append([f"k = {k}", s, time_rise(sw)])
            out["cells"].append({"k": k, "seed": s, "hypervolume": hv["hypervolume"],
                                 "hypervolume_low": lo, "hypervolume_high": hi,
                                 "hv_target_met": met, "paper_row_dominated": dom})  # fmt: skip
        pooled = pooled_hypervolume(sweeps)
        if pooled is not None:
            hv_rows.append([f"k = {k}", "pooled", f"{pooled.value:.2f} [{pooled.lo:.2f}, "
                            f"{pooled.hi:.2f}]", HV_TARGET[k], PAPER_HV[k],
                            "yes" if pooled.value >= HV_TARGET[k] else "no"])  # fmt: skip
            out["cells"].append({"k": k, "seed": "pooled", "hypervolume": pooled.value,
                                 "hypervolume_low": pooled.lo, "hypervolume_high": pooled.hi})  # fmt: skip
    base_rows = []
    for s in seeds:
        stem = f"k1_targets{rs}"
        f = RESULTS / (f"{stem}.json" if s == 0 else f"{stem}_seed{s}/{stem}.json")
        if not f.is_file():
            continue
        for name, iv in baselines(f, args.placement).items():
            gap = PAPER_K1[name] - iv["mean"]
            base_rows.append([name, s, f"{iv['mean']:.2f} [{iv['lo']:.2f}, {iv['hi']:.2f}]",
                              PAPER_K1[name], f"{gap:+.2f}",
                              "yes" if gap <= BASELINE_GAP else "no"])  # fmt: skip
    oracle_rows = []
    for k, s in ((k, s) for k in ks for s in seeds):
        f = RESULTS / f"oracle_front_k{k}{rs}{'' if s == 0 else f'_s{s}'}.json"
        if f.is_file():
            o = json.loads(f.read_text())
            oracle_rows.append([f"k = {k}", o["seed"], o["episodes"], o["beam"],
                                f"{o['hypervolume']:.2f}", f"{o.get('front_hypervolume', 0):.2f}",
                                f"{o.get('union_hypervolume', 0):.2f}", HV_TARGET[k]])  # fmt: skip
    text = (
        f"# Issue #12 targets (fronts: `{shown(args.fronts)}`, placement {args.placement}"
        f"{rule_note(rule, f', end rule {rule}')})\n\n"
        f"Command: `python experiments/learner_targets.py --fronts {shown(args.fronts)} "
        f"--placement {args.placement} --seeds {args.seeds}"
        f"{rule_note(rule, f' --end-rule {rule}')}`. Assigned costs, 100 episodes per "
        "preference, 27 preferences; intervals 95 %."
        + rule_note(rule, f" Every episode ends by {rule} (fronts, baselines, search).")
        + "\n\n## Hypervolume (reference util 0.70, "
        "time 70; bootstrap over episodes, resampled jointly across preferences)\n\n"
        + markdown_table(
            ["front", "seed", "hypervolume", "target", "paper (figure)", "met"], hv_rows
        )  # fmt: skip
        + "\n\n## The paper's STEP-k rows (w = 0.95): a point of the front dominating each\n\n"
        + markdown_table(["row", "seed", "paper util / time", "dominated", "point"], row_rows)
        + "\n\n## Time falls as w_time rises: the largest rise between neighbouring preferences\n\n"
        + markdown_table(["front", "seed", "largest rise [95 %]"], mono_rows)
        + "\n\n## k = 1 baselines (`k1_targets.py`), within "
        + f"{BASELINE_GAP:g} points of the paper\n\n"
        + markdown_table(["row", "seed", "util %", "paper", "paper - ours", "within"], base_rows)
    )
    if oracle_rows:
        text += (
            "\n\n## Reference: clairvoyant beam search (`oracle_front.py`)\n\n"
            + markdown_table(
                [
                    "front",
                    "seed",
                    "episodes",
                    "beam",
                    "search HV",
                    "network HV",
                    "union HV",
                    "target",
                ],
                oracle_rows,
            )  # fmt: skip
        )
    path = write(args.out, f"learner_targets{rs}.md", text + "\n")
    write_json(path.with_suffix(".json"), out)
    print(path)


if __name__ == "__main__":
    main()

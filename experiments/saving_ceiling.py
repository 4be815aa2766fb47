"""How much time a face choice can save in the cell: the baseline's own episodes repriced.

STEP saves time against ReorientSpace-3 by choosing faces (mostly tops, which need no
reorientation and hold at faster speed levels) and, secondly, by its packing. This script
asks how far the first part can go at the baseline's utilization, from stored episodes
only (no physics is played). For each episode of the baseline row, every executed side-face
action is repriced:

* ``no reorientation``: its measured seconds less its measured reorientation (the wrist
  turn and any staging detour), the carry kept at the level its side grip needed;
* ``top pick``: the mean measured seconds of the ``--k`` placed top-face actions (of every
  row in the store) nearest to the item: the same top surface, then nearest in
  ``|log mass| + 0.5 |log footprint area|``, so that the load rule's speed level (mass,
  seal, cups on the face) is matched by measurement, not by a model.

Top-face actions and refusals keep their measured seconds. The second figure is a ceiling
on what picking tops saves at the baseline's packing: a policy that packs as much as the
baseline saves more only by needing fewer or faster actions. Each saving is in % of the
baseline's mean episode seconds, with a 95 % bootstrap interval over episodes, beside the
measured savings of the store's STEP rows (``real_world_table.paired``).

    python experiments/saving_ceiling.py --store experiments/results/physics_runs_whole_r9
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
from common import RESULTS, markdown_table, shown, write
from decision_rows import iv, load
from real_world_table import paired, time_saved


def top_picks(records: list[dict]) -> np.ndarray:
    """(n, 4) placed top-face actions: surface, mass (kg), footprint (cells), seconds."""
    out = []
    for rec in records:
        dims = {int(it["id"]): it["dims"] for it in rec["items"]}
        for a in rec["sim"]["actions"]:
            if a["face"] == "top" and a["outcome"] == "placed":
                d = dims[int(a["item"])]
                out.append((a["surface"], a["mass_kg"], d[0] * d[1], a["total_s"]))
    return np.asarray(out, float).reshape(-1, 4)


def top_time(tops: np.ndarray, surface: int, mass: float, area: float, k: int) -> float:
    """Mean seconds of the ``k`` top picks of ``surface`` nearest in mass and footprint."""
    same = tops[tops[:, 0] == surface]
    if len(same) == 0:
        raise SystemExit(f"no placed top pick of surface {surface} in the store")
    dist = np.abs(np.log(same[:, 1] / mass)) + 0.5 * np.abs(np.log(same[:, 2] / area))
    return float(same[np.argsort(dist, kind="stable")[:k], 3].mean())


def repriced(rec: dict, tops: np.ndarray, k: int) -> dict:
    """The episode's seconds as measured, without reorientation, and with top picks."""
    items = {int(it["id"]): it for it in rec["items"]}
    no_turn = top = 0.0
    sides = 0
    for a in rec["sim"]["actions"]:
        if a["face"] == "top" or a["outcome"] != "placed":
            continue
        it = items[int(a["item"])]
        sides += 1
        no_turn += a["reorient_s"]
        area = it["dims"][0] * it["dims"][1]
        top += a["total_s"] - top_time(tops, it["surfaces"]["top"], a["mass_kg"], area, k)
    t = float(rec["total_time"])
    return {"measured": t, "no_reorientation": t - no_turn, "top_pick": t - top, "sides": sides}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", type=Path, default=RESULTS / "physics_runs_whole_r9")
    ap.add_argument("--baseline", default="reorient-space-contact")
    ap.add_argument("--k", type=int, default=15, help="top picks averaged per item")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    if args.k < 1:
        raise SystemExit(f"--k must be >= 1, got {args.k}")
    folders = sorted(p for p in args.store.iterdir() if p.is_dir())
    rows = {p.name: load(p) for p in folders}
    if args.baseline not in rows or not rows[args.baseline]:
        raise SystemExit(f"no row {args.baseline!r} in {args.store}; allowed: {', '.join(rows)}")
    tops = top_picks([r for recs in rows.values() for r in recs])
    base = sorted(rows[args.baseline], key=lambda r: r["sim"]["episode"])
    per = [repriced(r, tops, args.k) for r in base]
    t = {
        key: np.array([p[key] for p in per]) for key in ("measured", "no_reorientation", "top_pick")
    }
    data = {
        "store": shown(args.store),
        "baseline": args.baseline,
        "k": args.k,
        "top_picks": len(tops),
        "side_actions": int(sum(p["sides"] for p in per)),
        "actions": int(sum(len(r["sim"]["actions"]) for r in base)),
        "baseline_s_per_episode": round(float(t["measured"].mean()), 1),
        "no_reorientation_saving_pct": time_saved(t["no_reorientation"], t["measured"], args.seed),
        "top_pick_saving_pct": time_saved(t["top_pick"], t["measured"], args.seed),
        "step_rows": {
            name: paired(recs, base, args.seed)
            for name, recs in rows.items()
            if name.startswith("step") and recs
        },
    }

    table = [
        [f"{args.baseline}, side picks without their reorientation",
         iv(data["no_reorientation_saving_pct"]), "0 (same packing)"],
        [f"{args.baseline}, side picks at their item's top-pick seconds",
         iv(data["top_pick_saving_pct"]), "0 (same packing)"],
    ]  # fmt: skip
    for name, vs in data["step_rows"].items():
        table.append([f"{name} (measured)", iv(vs["time_saved_pct"]), iv(vs["util_lost_pts"])])
    text = (
        f"# What a face choice can save: {shown(args.store)}\n\n"
        f"`python experiments/saving_ceiling.py --store {shown(args.store)} --baseline "
        f"{args.baseline} --k {args.k}`. The baseline's {data['actions']} actions "
        f"({data['side_actions']} side picks) repriced from stored episodes; top-pick seconds "
        f"are the mean of the {args.k} nearest of {data['top_picks']} placed top picks in the "
        "store (same surface, nearest in mass and footprint). Savings in % of the baseline's "
        f"mean episode ({data['baseline_s_per_episode']} s), 95 % bootstrap intervals over "
        "episodes.\n\n"
        + markdown_table(["episodes", "time saved vs baseline %", "util lost pts"], table)
    )
    name = f"saving_ceiling_{args.store.name}"
    write(args.out, f"{name}.md", text)
    write(args.out, f"{name}.json", json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""The operator's physics row of stored closed-loop episodes (no physics is played).

For each policy folder of a store (``e*.json`` records), the figures an operator reads
(``bridge.metrics.decision_row``): decisions (every item-face the planner chose, executed
or refused), placed per decision and on target per action with Wilson intervals,
refusals by cause, the reject lane (diverted and filtered) and the boxes outside as a share
of the boxes that entered the cell, boxes knocked off per placed box, utilization of the
grid and of the physical bin, simulated cycle seconds per placed box and boxes per hour,
and every box that entered the cell by its fate (``bridge.metrics.box_fates``), beside
issue 33's targets. ``--against STORE``: the utilization of each row against the same
row of another store, paired on the episode index (same item streams and seeds), with a
bootstrap interval of the difference.

    python experiments/decision_rows.py [--store experiments/results/physics_runs_r22]
        [--against experiments/results/physics_runs_r21]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from common import RESULTS, markdown_table, shown, write

TARGETS = {
    "placed_per_decision_pct": (">=", 97.0),
    "refused_per_decision_pct": ("<=", 2.0),
    "lane_pct": ("<=", 1.0),
    "knocked_off_pct": ("<=", 0.5),
    "outside_pct": ("<=", 0.5),
}
"""Issue 33's targets on the point values (20 held-out seeds a policy)."""


def iv(d: dict, f: str = ".1f") -> str:
    return f"{d['value']:{f}} [{d['lo']:{f}}, {d['hi']:{f}}]"


def met(row: dict) -> str:
    """The targets the row's point values miss, or 'all met'."""
    miss = [k.replace("_pct", "") for k, (op, t) in TARGETS.items()
            if not (row[k]["value"] >= t if op == ">=" else row[k]["value"] <= t)]  # fmt: skip
    return "all met" if not miss else "misses " + ", ".join(miss)


def load(folder: Path) -> list[dict]:
    from step_sim.files import read_json
    from step_sim.packing import validate_record

    recs = [read_json(f, "record") for f in sorted(folder.glob("e*.json"))]
    recs = [r for r in recs if isinstance(r, dict) and "sim" in r]
    for r in recs:
        validate_record(r)
    return recs


def util_change(recs: list[dict], before: list[dict], seed: int) -> dict | None:
    """Utilization on target of the grid (points): this store's minus the other's, paired."""
    from step_sim.bridge.metrics import util_on_target
    from step_sim.stats import bootstrap_mean

    old = {r["sim"]["episode"]: r for r in before}
    pairs = [(r, old[r["sim"]["episode"]]) for r in recs if r["sim"]["episode"] in old]
    if not pairs:
        return None
    diff = [100 * (util_on_target(a) - util_on_target(b)) for a, b in pairs]
    return bootstrap_mean(diff, seed).to_json(2)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", type=Path, default=RESULTS / "physics_runs_r21")
    ap.add_argument("--against", type=Path, default=None, help="store to pair utilization with")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    from step_sim.bridge.metrics import BOX_FATES, physics_row

    rows, sums, data = [], [], {}
    for folder in sorted(p for p in args.store.iterdir() if p.is_dir()):
        recs = load(folder)
        if not recs:
            continue
        row = physics_row(recs, seed=args.seed)
        before = load(args.against / folder.name) if args.against is not None and (
            args.against / folder.name).is_dir() else []  # fmt: skip
        change = util_change(recs, before, args.seed) if before else None
        data[folder.name] = {**row, "util_change_pts": change}
        causes = ", ".join(f"{k} {v}" for k, v in row["refused_by_cause"].items()) or "-"
        rows.append([folder.name, len(recs), row["decisions"], row["actions"],
                     iv(row["on_target_pct"]), iv(row["placed_per_decision_pct"]),
                     iv(row["refused_per_decision_pct"]), causes, iv(row["lane_pct"]),
                     iv(row["knocked_off_pct"]), iv(row["outside_pct"]),
                     iv(row["util_on_target_pct"]), iv(change) if change else "-",
                     iv(row["util_of_bin_pct"]), iv(row["cycle_s_per_placed"]),
                     iv(row["boxes_per_hour"], ".0f"), met(row)])  # fmt: skip
        b = row["boxes"]
        sums.append([folder.name, b["entered"], *(b[k] for k in BOX_FATES), b["tipped"]])
    head = ["row", "episodes", "decisions", "actions", "on target / action %",
            "placed / decision %", "refused / decision %", "refused by cause",
            "diverted + filtered / box %", "knocked off / placed %", "outside / box %",
            "util of grid %", "util change pts", "util of bin %", "cycle s / placed",
            "boxes / h", "targets"]  # fmt: skip
    against = f"; util change against `{shown(args.against)}`, paired" if args.against else ""
    targets = ", ".join(f"{k.replace('_pct', '')} {op} {t} %" for k, (op, t) in TARGETS.items())
    text = (f"# What an operator reads: {shown(args.store)}\n\n"
            f"`python experiments/decision_rows.py --store {shown(args.store)}"
            f"{' --against ' + shown(args.against) if args.against else ''}`; rates with "
            "Wilson intervals, means with bootstrap intervals over episodes"
            f"{against}. Targets (issue 33): {targets}.\n\n" + markdown_table(head, rows)
            + "\n\nEvery box that entered the cell, by its fate:\n\n"
            + markdown_table(["row", "entered", *(k.replace("_", " ") for k in BOX_FATES),
                              "(tipped)"], sums))  # fmt: skip
    name = f"decision_rows_{args.store.name}"
    write(args.out, f"{name}.md", text)
    write(args.out, f"{name}.json", json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""The per-decision physics row of stored closed-loop episodes (no physics is played).

For each policy folder of a store (``e*.json`` records), the figures an operator reads
(``bridge.metrics.decision_row``): decisions (every item-face the planner chose, executed
or refused), placed per decision and on target per action with Wilson intervals,
refusals by cause, boxes diverted / filtered / knocked off, utilization of the grid and
of the physical bin, and simulated cycle seconds per placed box.

    python experiments/decision_rows.py [--store experiments/results/physics_runs_r21]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from common import RESULTS, markdown_table, shown, write


def iv(d: dict) -> str:
    return f"{d['value']:.1f} [{d['lo']:.1f}, {d['hi']:.1f}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", type=Path, default=RESULTS / "physics_runs_r21")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    from step_sim.bridge.metrics import physics_row
    from step_sim.files import read_json
    from step_sim.packing import validate_record

    rows, data = [], {}
    for folder in sorted(p for p in args.store.iterdir() if p.is_dir()):
        recs = [read_json(f, "record") for f in sorted(folder.glob("e*.json"))]
        recs = [r for r in recs if isinstance(r, dict) and "sim" in r]
        if not recs:
            continue
        for r in recs:
            validate_record(r)
        row = physics_row(recs)
        data[folder.name] = row
        causes = ", ".join(f"{k} {v}" for k, v in row["refused_by_cause"].items()) or "-"
        rows.append([folder.name, len(recs), row["decisions"], row["actions"],
                     iv(row["on_target_pct"]), iv(row["placed_per_decision_pct"]), causes,
                     row["diverted"], row["filtered"], iv(row["knocked_off_pct"]),
                     iv(row["util_on_target_pct"]), iv(row["util_of_bin_pct"]),
                     iv(row["cycle_s_per_placed"])])  # fmt: skip
    head = ["row", "episodes", "decisions", "actions", "on target / action %",
            "placed / decision %", "refused by cause", "diverted", "filtered",
            "knocked off / placed %", "util of grid %", "util of bin %",
            "cycle s / placed"]  # fmt: skip
    text = (f"# What an operator reads: {shown(args.store)}\n\n"
            "`python experiments/decision_rows.py`; rates with Wilson intervals, means with "
            "bootstrap intervals over episodes.\n\n" + markdown_table(head, rows))  # fmt: skip
    name = f"decision_rows_{args.store.name}"
    write(args.out, f"{name}.md", text)
    write(args.out, f"{name}.json", json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""The real-world table's rows of both bins side by side (issue 34): the paper's
10 x 10 x 10 grid centred in the 92 x 112 x 80 cm bin against the whole-bin grid
(11 x 14 x 10), each from its own ``real_world_table.py`` run (``real_world_table.json``;
no physics is played here). The same item streams and seeds play in both (episode i of
seed S), so a row's two bins differ only in the grid the planner packs.

    python experiments/bins_table.py --paper experiments/results/physics_r24 \\
        --whole experiments/results/physics_whole_r9
"""

from __future__ import annotations

import argparse
from pathlib import Path

from common import RESULTS, markdown_table, shown, write

from step_sim.files import read_json

COLUMNS = (
    ("placed_per_decision_pct", "placed / decision %", ".1f"),
    ("refused_per_decision_pct", "refused / decision %", ".1f"),
    ("lane_pct", "diverted + filtered / box %", ".1f"),
    ("util_on_target_pct", "util of grid %", ".1f"),
    ("util_of_bin_pct", "util of bin %", ".1f"),
    ("episode_s", "measured s / episode", ".0f"),
    ("boxes_per_hour", "boxes / h", ".0f"),
)


def iv(d: dict, f: str) -> str:
    return f"{d['value']:{f}} [{d['lo']:{f}}, {d['hi']:{f}}]"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--paper", type=Path, default=RESULTS / "physics_r24")
    ap.add_argument("--whole", type=Path, default=RESULTS / "physics_whole_r9")
    ap.add_argument("--out", type=Path, default=RESULTS)
    args = ap.parse_args()
    rows = []
    for bin_name, folder in (("paper", args.paper), ("whole", args.whole)):
        table = read_json(folder / "real_world_table.json", "real-world table")
        for name, res in table.items():
            row, vs = res["row"], res.get("vs_reorient_space")
            rows.append([bin_name, name, row["episodes"],
                         *(iv(row[key], f) for key, _, f in COLUMNS),
                         iv(vs["time_saved_pct"], ".1f") if vs else "-",
                         iv(vs["util_lost_pts"], ".1f") if vs else "-",
                         res.get("baseline", "reorient-space") if vs else "-"])  # fmt: skip
    header = ["bin", "row", "episodes", *(label for _, label, _ in COLUMNS),
              "time saved vs RS-3 %", "util lost vs RS-3 pts", "RS-3 row"]  # fmt: skip
    text = (
        "# The real-world table on both bins (pack_buffer3, held-out seed 0)\n\n"
        f"Paper's grid: `{shown(args.paper)}/real_world_table.md`; whole bin: "
        f"`{shown(args.whole)}/real_world_table.md`. Utilization of the bin is of the "
        "92 x 112 x 80 cm bin's inner volume (the paper's real cell: STEP-3 60 %, "
        "ReorientSpace-3 63 %); intervals 95 % (Wilson for rates, bootstrap for means and "
        "paired differences).\n\n" + markdown_table(header, rows)
    )
    write(args.out, "bins_table.md", text)


if __name__ == "__main__":
    main()

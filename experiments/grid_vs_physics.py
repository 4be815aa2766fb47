"""Grid against physics, per action of closed-loop episodes (records of
``experiments/real_world_table.py`` or ``evaluate --sim --records``).

* Time: the planning cost the grid used (``planned_s``, the table's mean for the item-face)
  against the seconds physics measured (``total_s``): mean absolute error and Spearman
  rank correlation, overall and per face x surface; a scatter plot.
* Stability: the share of grid placements that physics tipped (> 15 deg) or moved
  (> 50 mm), by the support case the grid accepted them under (``SupportCase``: floor,
  full, majority, hull), where the record has it (``sim.actions[*].support``).

    python experiments/grid_vs_physics.py experiments/results/real_world/*.json

(``real_world/`` is written from the episode store by ``real_world_table.py --play 0``.)

``--table PATH`` prices every action by that cost table instead of the record's own
``planned_s`` (the item's dims and surfaces from the record, the action's face, belt slot
and target cell): rows planned with different tables compared on one, e.g. the paper
grid's table against the one measured in the whole bin
(``--table assets/costs/measured_slot_whole.json``). The bias (mean measured minus
planned seconds) is reported beside the MAE.
"""

from __future__ import annotations

import argparse
from collections import defaultdict
from pathlib import Path

import numpy as np
from common import markdown_table, write
from scipy.stats import spearmanr

from step_sim.files import save_figure, write_json
from step_sim.packing import Item, TableCost, load_records
from step_sim.stats import bootstrap_mean, wilson

SURFACES = ("smooth", "taped", "labeled")
MOVED_MM, TIPPED_DEG = 50.0, 15.0


def _agreement(planned: np.ndarray, measured: np.ndarray, seed: int) -> dict:
    rho = float(spearmanr(planned, measured).statistic) if len(planned) > 2 else float("nan")
    return {
        "n": int(len(planned)),
        "mae_s": bootstrap_mean(np.abs(planned - measured), seed).to_json(3),
        "spearman": None if np.isnan(rho) else round(rho, 3),
        "bias_s": round(float(np.mean(measured - planned)), 3) if len(planned) else None,
    }


def repriced(records: list[dict], table: TableCost) -> list[dict]:
    """Each record's timed actions with ``planned_s`` the time ``table`` gives them."""
    out = []
    for rec in records:
        items = {it["id"]: Item(it["id"], tuple(it["dims"]), it["surfaces"]) for it in rec["items"]}
        rotated = {p["item"]: bool(p.get("rotated", False)) for p in rec["placements"]}
        for a in rec["sim"]["actions"]:
            if a.get("planned_s") in (None, ""):
                continue
            s = table.time_cost(items[a["item"]], a["face"], rotated.get(a["item"], False),
                                position=a.get("cell"), slot=a.get("slot"))  # fmt: skip
            out.append({**a, "planned_s": s})
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("records", nargs="+", type=Path)
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--table", type=Path, default=None,
                    help="price every action by this cost table (default: the record's plan)")  # fmt: skip
    args = ap.parse_args()
    table = None if args.table is None else TableCost.from_json(args.table)
    records = [rec for p in args.records for rec in load_records(p)]
    acts = [a for rec in records for a in rec["sim"]["actions"]]
    if table is None:
        timed = [a for a in acts if a.get("planned_s") not in (None, "")]
    else:
        timed = repriced(records, table)
    planned = np.array([float(a["planned_s"]) for a in timed])
    measured = np.array([float(a["total_s"]) for a in timed])
    result = {"all": _agreement(planned, measured, args.seed), "by_face_surface": {}}
    groups = defaultdict(list)
    for i, a in enumerate(timed):
        groups[(a["face"], SURFACES[int(a["surface"])])].append(i)
    rows = []
    for (face, surf), idx in sorted(groups.items()):
        ag = _agreement(planned[idx], measured[idx], args.seed)
        result["by_face_surface"][f"{face}/{surf}"] = ag
        rows.append([face, surf, ag["n"], f"{ag['mae_s']['value']:.2f} [{ag['mae_s']['lo']:.2f}, "
                     f"{ag['mae_s']['hi']:.2f}]", ag["spearman"] if ag["spearman"] is not None else "-"])  # fmt: skip
    by_case = defaultdict(lambda: [0, 0])
    for a in acts:
        if "support" in a and a.get("released"):
            moved = a["tilt_deg"] > TIPPED_DEG or a["settle_mm"] > MOVED_MM
            by_case[a["support"]][0] += int(moved)
            by_case[a["support"]][1] += 1
    result["stability"] = {c: wilson(m, n).scaled(100).to_json(1) for c, (m, n) in by_case.items()}
    a = result["all"]
    if table is not None:
        result["table"] = str(args.table)
    priced = "the record's plan" if table is None else f"`{args.table}`"
    command = " ".join(map(str, args.records)) + ("" if table is None else f" --table {args.table}")
    text = (
        f"# Grid vs physics ({len(acts)} actions, {len(timed)} with a planned time)\n\n"
        f"Command: `python experiments/grid_vs_physics.py {command}`\n\n"
        f"Planned seconds: {priced}.\n\n"
        f"All actions: MAE {a['mae_s']['value']:.2f} s [{a['mae_s']['lo']:.2f}, "
        f"{a['mae_s']['hi']:.2f}], Spearman {a['spearman']}, bias (measured - planned) "
        f"{a['bias_s']:+.2f} s.\n\n"
        + markdown_table(["face", "surface", "actions", "MAE s [95 %]", "Spearman"], rows)
    )
    if by_case:
        text += "\nGrid placements that physics tipped or moved (> 50 mm / 15 deg), by support case:\n\n"
        text += markdown_table(
            ["support case", "released", "tipped or moved % [95 %]"],
            [[c, n, f"{result['stability'][c]['value']:.1f} [{result['stability'][c]['lo']:.1f}, "
              f"{result['stability'][c]['hi']:.1f}]"] for c, (m, n) in sorted(by_case.items())],
        )  # fmt: skip
    else:
        text += "\n(These records carry no support case per action: no stability table.)\n"
    write(args.out, "grid_vs_physics.md", text)
    write_json(args.out / "grid_vs_physics.json", result)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(4.5, 4.5))
    for face in sorted({a["face"] for a in timed}):
        idx = [i for i, a in enumerate(timed) if a["face"] == face]
        ax.scatter(planned[idx], measured[idx], s=10, label=face)
    hi = float(max(planned.max(), measured.max())) * 1.05 if len(timed) else 1.0
    ax.plot([0, hi], [0, hi], "k:", lw=1)
    ax.set_xlabel("planned s (cost table)")
    ax.set_ylabel("measured s (physics)")
    ax.legend(fontsize=7)
    fig.tight_layout()
    save_figure(fig, args.out / "grid_vs_physics.png", dpi=120)


if __name__ == "__main__":
    main()

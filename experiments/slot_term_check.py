"""Does the table's conveyor-slot term predict episode actions better? A held-out check.

The slot term (``assets/costs/measured_slot.json``, ``step_sim.calibrate.slots``) was
fitted on calibration runs only. Closed-loop episodes record each action's belt slot
(``sim.actions[*].slot``) and its planning cost. For the actions of episodes that planned
with the table *without* the slot term, this prices each action again with the term
added (``planned_s + add[face][slot]``, clipped at zero as the cost model does) and
compares both against the measured seconds: mean absolute error, mean signed error
(measured - planned) per face, and the paired MAE difference with its 95 % bootstrap
interval over actions.

    python experiments/slot_term_check.py experiments/results/physics_runs_r21/reorient-space
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from common import markdown_table, write

from step_sim.files import read_json, write_json
from step_sim.packing import FACES
from step_sim.packing.costs_slot import slot_term
from step_sim.stats import bootstrap_mean


def actions(folders: list[Path]) -> list[dict]:
    """The timed actions with a recorded slot of the episode records in ``folders``."""
    out = []
    for folder in folders:
        for path in sorted(folder.glob("e*.json")):
            for a in read_json(path, "stored episode")["sim"]["actions"]:
                if a.get("slot") is not None and a.get("planned_s") is not None:
                    out.append(a)
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", type=Path, help="store rows planned without the term")
    ap.add_argument("--table", type=Path, default=Path("assets/costs/measured_slot.json"))
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    term = slot_term(read_json(args.table, "cost table"))
    acts = actions(args.folders)
    measured = np.array([a["total_s"] for a in acts], float)
    plain = np.array([a["planned_s"] for a in acts], float)
    slotted = np.array([max(0.0, a["planned_s"] + term.offset(a["face"], a["slot"])) for a in acts])
    gain = bootstrap_mean(np.abs(measured - plain) - np.abs(measured - slotted), args.seed)
    rows, result = [], {"actions": len(acts), "mae_gain_s": gain.to_json(3), "by_face": {}}
    for face in FACES:
        idx = [i for i, a in enumerate(acts) if a["face"] == face]
        if not idx:
            continue
        m, p, s = measured[idx], plain[idx], slotted[idx]
        by = {"n": len(idx), "mae_plain": round(float(np.abs(m - p).mean()), 3),
              "mae_slot": round(float(np.abs(m - s).mean()), 3),
              "bias_plain": round(float((m - p).mean()), 3),
              "bias_slot": round(float((m - s).mean()), 3)}  # fmt: skip
        result["by_face"][face] = by
        rows.append([face, by["n"], by["mae_plain"], by["mae_slot"], by["bias_plain"],
                     by["bias_slot"]])  # fmt: skip
    cmd = " ".join(["python experiments/slot_term_check.py", *sys.argv[1:]])
    text = (
        f"# The slot term on held-out episode actions ({len(acts)} actions)\n\n"
        f"Command: `{cmd}`\n\nMAE without the term minus with it: {gain.value:.3f} s "
        f"[{gain.lo:.3f}, {gain.hi:.3f}] (positive: the term predicts better).\n\n"
        + markdown_table(
            [
                "face",
                "actions",
                "MAE s, table",
                "MAE s, + slot term",
                "mean error s, table",
                "mean error s, + slot term",
            ],
            rows,
        )  # fmt: skip
    )
    write(args.out, "slot_term_check.md", text)
    write_json(args.out / "slot_term_check.json", result)


if __name__ == "__main__":
    main()

"""Calibration trials picked from each conveyor slot of pack_buffer3.

The calibration runs every trial on pack_buffer1: one box alone in one slot, at the
middle of pack_buffer3's three. This script takes calibration trials of the shipped plan
(surface 0, side faces, a seeded sample) and runs each one three times on pack_buffer3:
three equal boxes on the belt, with the trial's box picked from slot 0, 1 or 2 and placed
at the trial's floor target. It prints and writes the mean total and reorientation
seconds per face x slot, with their 95 % bootstrap intervals.

    python experiments/slot_effect.py --faces front,back,left,right --boxes 10 \
        --out experiments/results/slot_effect.json

(each face draws its own sample, so ``--faces`` may be split across processes and the
outputs merged with ``--merge A.json B.json``.) The runs are the calibration's slot runs
(``step_sim.calibrate.slots.run_slot_trial``); ``step-sim calibrate --slot-boxes`` turns
such runs, paired with the same trial alone, into the table's slot term.
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from step_sim.calibrate.plan import plan_trials
from step_sim.calibrate.slots import run_slot_trial
from step_sim.control.outcome import Outcome
from step_sim.files import write_json
from step_sim.stats import bootstrap_mean

SLOTS = (0, 1, 2)


def main() -> None:
    from step_sim import sim

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--faces", default="front,back,left,right")
    ap.add_argument("--boxes", type=int, default=8, help="sampled trials per face")
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--out", default="experiments/results/slot_effect.json")
    ap.add_argument("--merge", nargs="+", help="summarize these outputs' trials instead")
    args = ap.parse_args()
    if args.merge:
        from step_sim.files import read_json

        rows = [r for path in args.merge for r in read_json(path, "slot-effect output")["trials"]]
        write_json(args.out, {"trials": rows, "summary": summarize(rows)})
        return
    plan = [t for t in plan_trials(20, 0) if t["category"] == 0 and "size_class" not in t]
    rows = []
    for face in args.faces.split(","):
        pool = [t for t in plan if t["face"] == face]
        # a generator per face: the sample of a face does not depend on the others asked
        rng = np.random.default_rng([args.seed, sim.FACES.index(face)])
        for k in rng.choice(len(pool), args.boxes, replace=False):
            trial = pool[int(k)]
            for slot in SLOTS:  # the calibration's slot run: three equal boxes on the belt
                r = run_slot_trial({**trial, "slot": slot})
                rows.append({k: r[k] for k in ("face", "dims", "slot", "outcome", "total_s",
                                               "reorient_s")})  # fmt: skip
    write_json(args.out, {"trials": rows, "summary": summarize(rows)})


def summarize(rows: list[dict]) -> dict:
    """Mean total and reorientation seconds of the placed trials per face x slot (95 %
    bootstrap intervals); printed as well."""
    placed = defaultdict(list)
    for r in rows:
        if r["outcome"] == Outcome.PLACED:
            placed[(r["face"], r["slot"])].append(r)
    summary = {}
    for (face, slot), rs in sorted(placed.items()):
        cell = {}
        for key in ("total_s", "reorient_s"):
            iv = bootstrap_mean([r[key] for r in rs], seed=0)
            cell[key] = [round(iv.value, 2), round(iv.lo, 2), round(iv.hi, 2)]
        summary[f"{face}/{slot}"] = {"n": len(rs), **cell}
        print(f"{face:5s} slot {slot}: n {len(rs):2d}, total {cell['total_s']}, "
              f"reorient {cell['reorient_s']}")  # fmt: skip
    return summary


if __name__ == "__main__":
    main()

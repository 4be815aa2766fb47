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
outputs merged with ``--merge A.json B.json``.)
"""

from __future__ import annotations

import argparse
from collections import defaultdict

import numpy as np

from step_sim.calibrate.plan import plan_trials
from step_sim.files import write_json
from step_sim.stats import bootstrap_mean

SLOTS = (0, 1, 2)


def run_from_slot(trial: dict, env, slot: int) -> dict:
    """Execute ``trial`` on a reset pack_buffer3 cell, picking the box in ``slot``."""
    from step_sim.bridge import placement_target
    from step_sim.bridge.pose import slide_direction
    from step_sim.control.executor import Executor, PlaceTarget
    from step_sim.control.executor_config import ExecutorConfig
    from step_sim.control.grasp import place_rotation
    from step_sim.control.physics_cell import task_cell

    env.reset()
    task, cell = env.task, task_cell(env)
    box = task.slots[slot]
    size = (np.abs(place_rotation(trial["face"])) @ np.array(trial["dims"], float)).astype(int)
    placement = {"face": trial["face"], "rotated": False, "position": trial["position"],
                 "size": size.tolist()}  # fmt: skip
    centre, R, wall = placement_target(task, placement, trial["dims"])
    empty = np.zeros(task.bin.grid[:2], int)
    slide = slide_direction(empty, trial["position"], size, task.bin.layout.wall_gaps)
    ex = Executor(cell, ExecutorConfig(retreat=False))
    m = ex.execute(box, box, trial["face"], PlaceTarget(centre, R, wall, slide))
    return {"face": trial["face"], "dims": list(trial["dims"]), "slot": slot,
            "outcome": m.outcome.value, "total_s": m.total_s, "reorient_s": m.reorient_s}  # fmt: skip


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
            specs = [sim.BoxSpec(i, trial["dims"], dict.fromkeys(sim.FACES, 0)) for i in SLOTS]
            env = sim.load("pack_buffer3", 0, specs=specs)
            rows += [run_from_slot(trial, env, slot) for slot in SLOTS]
    write_json(args.out, {"trials": rows, "summary": summarize(rows)})


def summarize(rows: list[dict]) -> dict:
    """Mean total and reorientation seconds of the placed trials per face x slot (95 %
    bootstrap intervals); printed as well."""
    placed = defaultdict(list)
    for r in rows:
        if r["outcome"] == "placed":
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

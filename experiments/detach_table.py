"""The suction rig's detach accelerations: the seal model's table (sim/gripper.py).

A vertical lift of a box by the face under test (cups down, `sim/suction_rig.py`), at
rising accelerations; the smallest that drops the box, bisected to 0.5 m/s^2 (80: still
held at the rig's cap, 0: not even a quasi-static lift holds). The three cubes are the
seal model's reference rows; the narrow boxes show the cup-lip rule on faces one cell
wide. ``--seal-scale X`` measures them with the taped and labelled seals times X
(``SealModel.scaled``; the sensitivity study, ``seal_sensitivity.py``). Prints a markdown
table; ``--json FILE`` writes it too.

    python experiments/detach_table.py [--seal-scale X] [--json FILE]
"""

from __future__ import annotations

import argparse
import json
import time

from step_sim.sim.boxes import BoxSpec
from step_sim.sim.gripper import SealModel
from step_sim.sim.suction_rig import detach_acceleration

FACES = ("top", "front", "back", "left", "right")
REFERENCE_BOXES = ((3, 3, 3), (4, 4, 4), (5, 5, 5))
"""The seal model's reference rows (``SealModel``'s docstring)."""
BOXES = (*REFERENCE_BOXES, (1, 5, 4), (1, 3, 2), (2, 2, 2))
SURFACES = {0: "smooth", 1: "taped", 2: "labeled"}


def detach_rows(boxes=BOXES, seal_scale: float = 1.0, log=print) -> list[dict]:
    """Per box the detach acceleration (m/s^2, top face, tol 0.5) in each surface
    category with ``SealModel.scaled(seal_scale)``: ``{"dims", "kg", "detach"}`` rows;
    ``log`` gets each row's markdown line as it is measured."""
    seal = SealModel.scaled(seal_scale)
    rows = []
    for dims in boxes:
        vals = []
        for cat in SURFACES:
            spec = BoxSpec(0, dims, dict.fromkeys(FACES, cat))
            vals.append(round(detach_acceleration(spec, "top", seal=seal, tol=0.5), 1))
        rows.append({"dims": list(dims), "kg": round(spec.mass, 2), "detach": vals})
        cells = " | ".join(f"{v:g}" for v in vals)
        log(f"| {'x'.join(map(str, dims))} | {spec.mass:.2f} | {cells} |")
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=None)
    ap.add_argument(
        "--seal-scale",
        type=float,
        default=1.0,
        help="taped and labelled seal efficiencies times this (SealModel.scaled; 1: shipped)",
    )
    args = ap.parse_args()
    SealModel.scaled(args.seal_scale)  # its range check, before any lift
    t0 = time.perf_counter()
    print("| box | kg | " + " | ".join(SURFACES.values()) + " |\n|---|---|---|---|---|")
    rows = detach_rows(BOXES, args.seal_scale, log=lambda line: print(line, flush=True))
    print(f"({time.perf_counter() - t0:.0f} s)")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()

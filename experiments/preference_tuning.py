"""Pick a STEP row's preference on the grid twin, on a tuning seed the tables never use.

For each preference w_space in ``--w`` (w_time = 1 - w_space), the row's policy plays
``--episodes`` grid episodes of the physics store's spec (k = 3, the cell's tool-aware
placement and face mask, the row's planning table; ``physics_targets.grid_record``) on
``--seed``, and so does ReorientSpace-3. Printed and written per w: the time saved in % of
ReorientSpace-3's mean episode time and the utilization lost in points, paired over the
episodes with 95 % bootstrap intervals. The goal of issue #11 is >= 25 % saved at <= 3
points lost; the row's physics preference is the highest w_space whose point estimates
meet it with a margin, chosen here and then played once on the evaluation seed.

    python experiments/preference_tuning.py --row step-measured-slot --seed 1 \
        --episodes 20 --w 0.95,0.9,0.85,0.8,0.75 --out experiments/results/preference_tuning.json
    python experiments/preference_tuning.py --row step-measured-slot --seed 1 --bin whole \
        --episodes 20 --w 0.95,0.9,0.85,0.8,0.75,0.7,0.65 \
        --out experiments/results/preference_tuning_whole.json
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import physics_store as store
from real_world_table import paired_in_order

from step_sim.files import write_json


def twin(row: str, seed: int, episodes: int, w: tuple[float, float] | None = None,
         bin: str = "paper") -> list:  # fmt: skip
    """The row's grid-twin records of episodes 0..episodes-1 on ``bin`` (``w``: another
    preference)."""
    base = store.row_spec(row, seed, bin=bin)
    if w is not None:
        base = replace(base, preference=w)
    return [replace(base, index=i).build().play_grid() for i in range(episodes)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--row", default="step-measured-slot", help=f"one of {', '.join(store.ROWS)}")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--w", default="0.95,0.9,0.85,0.8,0.75", help="w_space values")
    ap.add_argument("--out", type=Path, default=Path("experiments/results/preference_tuning.json"))
    ap.add_argument("--bin", default="paper", help="packing bin (step_sim.bins)")
    args = ap.parse_args()
    base = twin("reorient-space", args.seed, args.episodes, bin=args.bin)
    out = {"row": args.row, "seed": args.seed, "episodes": args.episodes, "bin": args.bin,
           "points": []}  # fmt: skip
    for w in (float(v) for v in args.w.split(",")):
        recs = twin(args.row, args.seed, args.episodes, (w, round(1.0 - w, 6)), args.bin)
        p = paired_in_order(recs, base, args.seed)
        out["points"].append({"w_space": w, **p})
        print(f"w {w:.2f}: saved {p['time_saved_pct']['value']:5.1f} % "
              f"[{p['time_saved_pct']['lo']}, {p['time_saved_pct']['hi']}], util lost "
              f"{p['util_lost_pts']['value']:+.1f} pts", flush=True)  # fmt: skip
    write_json(args.out, out)


if __name__ == "__main__":
    main()

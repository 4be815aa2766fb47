"""What the cell's face mask removes, by face, and what would make each masked face work.

The grid of a physics episode plans only the item-faces the cups can carry
(``control.grip_check.CellGripFilter``: some grasp candidate holds the box at the slowest
level through the whole carry, from the belt's pose through the turn to every place
orientation the grid may choose). For ``--items`` boxes of the default item stream
(seeded), per face: the share masked, split by why, and what would make it executable:

* ``at the ends``: no candidate holds even at the grasp and tool down (the old check). If
  a smooth seal would hold it, the surface is the limit (a better seal, e.g. a foam lip, or
  more cups on the face: a second plate); otherwise the weight on the cups that fit the
  face is (a second plate, or another face);
* ``along the turn only``: some candidate holds at both ends but every one peels part-way
  through the turn to some place orientation. A regrasp at the staging table sets the box
  down turned about the vertical, which changes the turn: ``staging fixes`` counts those
  a turn of 90, 180 or 270 deg on the table makes hold to every place orientation.

The cost of a regrasp is measured: the planning table's ``fallback_s`` of the face and
surface (the calibrated seconds of a pick through the staging table), beside the face's
mean placed seconds. Items whose every face is masked go down the reject lane on arrival
(``filtered``). No physics is played: the check is the one the cell runs.

    python experiments/face_mask.py [--items 2000] [--seed 0]
"""

from __future__ import annotations

import json

import numpy as np
from common import markdown_table, parser, write


def face_status(dims, surfaces, seal) -> dict[str, str]:
    """Per face: 'ok', 'ends', 'ends-surface' (a smooth seal would hold it), 'turn' or
    'turn-staging' (a turn on the staging table makes it hold)."""
    from step_sim.cartons import CELL_M, FACES, carton_mass, carton_size_m
    from step_sim.control import grip_check as G

    he = carton_size_m(dims, CELL_M) / 2
    mass = carton_mass(dims, CELL_M)
    belt = G.rot_z(G.BOX_YAW)
    out = {}
    for face in FACES:
        eff = seal.efficiency(int(surfaces[face]))
        gs = G.carriable_grips(face, he, mass, eff, belt)
        if G.holds_every_place(gs, belt, face):
            out[face] = "ok"
        elif not gs:
            smooth = G.carriable_grips(face, he, mass, 1.0, belt)
            out[face] = "ends-surface" if smooth else "ends"
        else:
            staged = [G.rot_z(G.BOX_YAW + k * np.pi / 2) for k in (1, 2, 3)]
            fixed = any(
                G.holds_every_place(G.carriable_grips(face, he, mass, eff, R), R, face)
                for R in staged
            )
            out[face] = "turn-staging" if fixed else "turn"
    return out


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--items", type=int, default=2000)
    p.add_argument("--table", default="assets/costs/measured.json")
    args = p.parse_args()
    from collections import Counter

    from step_sim.cartons import FACES, SURFACES
    from step_sim.files import read_json
    from step_sim.packing import ItemSampler
    from step_sim.sim.gripper import SealModel
    from step_sim.stats import wilson

    rng = np.random.default_rng(np.random.SeedSequence(args.seed).spawn(1)[0])
    sampler = ItemSampler(low=1, high=5, rng=rng)
    seal, table = SealModel(), read_json(args.table, "cost table")
    counts = {f: Counter() for f in FACES}
    by_surface = {f: Counter() for f in FACES}
    filtered = 0
    for _ in range(args.items):
        item = sampler.next()
        st = face_status(tuple(int(d) for d in item.dims), item.surfaces, seal)
        filtered += all(v != "ok" for v in st.values())
        for f, v in st.items():
            counts[f][v] += 1
            if v != "ok":
                by_surface[f][int(item.surfaces[f])] += 1
    n = args.items

    def pct(k: int) -> str:
        ci = wilson(k, n).scaled(100)
        return f"{ci.value:.1f} [{ci.lo:.1f}, {ci.hi:.1f}]"

    rows, data = [], {}
    for f in FACES:
        c = counts[f]
        masked = n - c["ok"]
        cells = table["faces"][f]
        costs = ", ".join(f"{SURFACES[s]} {cells[str(s)]['fallback_s']:.1f} / "
                          f"{cells[str(s)]['mean_placed']:.1f}" for s in range(3))  # fmt: skip
        rows.append([f, pct(masked), c["ends"], c["ends-surface"], c["turn"], c["turn-staging"],
                     dict(sorted(by_surface[f].items())), costs])  # fmt: skip
        data[f] = {"masked": masked, **dict(c), "by_surface": dict(by_surface[f])}
    head = ["face", "masked % of items", "at the ends: weight", "at the ends: a smooth seal "
            "holds", "along the turn", "along the turn: a staging turn fixes",
            "masked by surface (0 smooth, 1 taped, 2 labeled)",
            "regrasp s / placed s by surface (measured)"]  # fmt: skip
    text = (f"# What the face mask removes ({n} items of the default stream, seed {args.seed})"
            f"\n\n`python experiments/face_mask.py --items {n} --seed {args.seed}`; shares "
            "with Wilson 95 % intervals; counts of items. Regrasp seconds: the table's "
            f"`fallback_s` (`{args.table}`), a pick through the staging table.\n\n"
            + markdown_table(head, rows)
            + f"\n\nItems with no face left (filtered on arrival): {pct(filtered)} %.\n")  # fmt: skip
    data["filtered"] = filtered
    data["items"] = n
    write(args.out, "face_mask.md", text)
    write(args.out, "face_mask.json", json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()

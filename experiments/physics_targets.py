"""Issue #10's targets table: closed-loop execution of three policies, 20 seeds each.

For ``step`` (step_k5.pt, w = 0.95 / 0.05), ``reorient-space`` and ``top-face-space`` on
pack_buffer3 with the measured table: on target %, boxes outside the bin %, tipped % (Wilson
95 % intervals over actions), utilization on target against the same policy's grid-only
utilization on the same seeds (paired, bootstrap interval of the difference), the share
of front and side faces in physics and on the grid, plans the cell refused before the
box moved (re-decided by the grid), and the causes of the actions not on target (first
failed attempt's outcome, final outcome).

Episodes come from the resumable store (``physics_store.py``): a run plays what is
missing, then tabulates everything stored, so the table can be filled over several
sessions. ``--play 0`` only tabulates.

    python experiments/physics_targets.py --episodes 20 --workers 2
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import physics_store as store
from common import markdown_table, write

from step_sim.bridge.metrics import lost_boxes, util_on_target
from step_sim.stats import bootstrap_mean, wilson

POLICIES = ("step", "reorient-space", "top-face-space")
SIDE = ("front", "back", "left", "right")


def grid_record(row: str, seed: int, index: int, cell_faces: bool = True) -> dict:
    """The same episode (k = 3, the cell's tool-aware placement, same seeds) on the grid;
    ``cell_faces`` False: without the mask of item-faces the cell's cups cannot hold."""
    from dataclasses import replace

    spec = replace(store.row_spec(row, seed), index=index, cell_faces=cell_faces)
    return spec.build().play_grid()


def side_share(faces: Counter) -> float:
    n = sum(faces.values())
    return 100.0 * sum(faces[f] for f in SIDE) / n if n else 0.0


def tabulate(row: str, recs: list[dict], seed: int) -> tuple[list, Counter]:
    from step_sim.control.outcome import Outcome

    acts = [a for r in recs for a in r["sim"]["actions"]]
    n = len(acts)
    outs = Counter(a["outcome"] for a in acts)
    grid = [grid_record(row, seed, r["sim"]["episode"]) for r in recs]
    free = [grid_record(row, seed, r["sim"]["episode"], cell_faces=False) for r in recs]
    util_phys = np.array([100 * util_on_target(r) for r in recs])
    util_grid = np.array([100 * g["utilization"] for g in grid])
    gap = bootstrap_mean(util_grid - util_phys, seed)
    faces_p = Counter(a["face"] for a in acts)
    faces_g = Counter(p["face"] for g in grid for p in g["placements"])
    faces_f = Counter(p["face"] for g in free for p in g["placements"])
    util_free = np.array([100 * g["utilization"] for g in free])
    rejected = sum(len(r["sim"].get("rejected", [])) for r in recs)
    diverted = sum(len(r["sim"].get("diverted", [])) for r in recs)
    causes: Counter = Counter()
    for a in acts:
        if a["outcome"] != Outcome.PLACED.value:
            first = a["attempts"][0] if a["attempts"] else a["outcome"]
            causes[(first, a["outcome"])] += 1

    def rate(k):
        w = wilson(k, n)
        return f"{100 * w.value:.1f} [{100 * w.lo:.1f}, {100 * w.hi:.1f}]"

    line = [
        row, len(recs), n, rate(outs["placed"]), rate(sum(lost_boxes(r) for r in recs)), rate(outs["tipped"]),
        f"{util_phys.mean():.1f}", f"{util_grid.mean():.1f}",
        f"{gap.value:.2f} [{gap.lo:.2f}, {gap.hi:.2f}]",  # the target is a 5.00-point bound
        f"{side_share(faces_p):.1f} / {side_share(faces_g):.1f}",
        f"{util_free.mean():.1f} / {side_share(faces_f):.1f}",
        sum(len(r["sim"].get("filtered", [])) for r in recs), rejected, diverted,
        f"{np.mean([sum(x['total_s'] for x in r['sim']['actions']) for r in recs]):.0f}",
    ]  # fmt: skip
    return line, causes


def main() -> None:
    args = store.parser(__doc__, POLICIES).parse_args()
    rows = [r.strip() for r in args.rows.split(",") if r.strip()]
    if args.play:
        # round-robin ``workers`` episodes per row at a time (played in parallel), so
        # every row grows together
        step = max(1, args.workers)
        for i in range(0, args.episodes, step):
            for row in rows:
                n = min(args.episodes, i + step)
                store.play_missing(args.store, row, n, args.seed, args.workers)
    lines, all_causes = [], Counter()
    for row in rows:
        recs = store.load(args.store, row, args.episodes)
        if not recs:
            continue
        line, causes = tabulate(row, recs, args.seed)
        lines.append(line + [", ".join(store.commits(args.store, row))])
        all_causes.update(causes)
    header = ["policy", "episodes", "actions", "on target % [95 %]", "outside % [95 %]",
              "tipped % [95 %]", "util on target %", "grid util %", "grid - physics pts [95 %]",
              "front+side % physics / grid", "grid without the cell mask: util % / front+side %",
              "items no face holds", "plans refused", "diverted", "measured s / episode",
              "commits"]  # fmt: skip
    cause_rows = [[f"{a} -> {b}", c] for (a, b), c in all_causes.most_common()]
    text = (
        f"# Physics targets (issue #10): pack_buffer3, closed loop, seed {args.seed}\n\n"
        f"Command: `python experiments/physics_targets.py --episodes {args.episodes} "
        f"--seed {args.seed}`; table `{store.TABLE}`; records in `{args.store}`. Grid "
        "utilization: the same spec played on the grid only (same item stream and policy "
        "seed), with the mask of item-faces the cell's cups cannot hold (control/grip_check.py) "
        "as in physics; the grid without that mask is shown beside it. Items no face holds "
        "go down the reject lane on arrival. Intervals: Wilson over actions for rates, "
        "bootstrap over episodes for the utilization gap.\n\n"
        + markdown_table(header, lines)
        + "\n\nActions not on target, by first failed attempt -> final outcome:\n\n"
        + markdown_table(["first attempt -> outcome", "actions"], cause_rows)
    )
    write(args.out, "physics_targets.md", text)


if __name__ == "__main__":
    main()

"""Creep carries measured in physics (``step_sim.calibrate.creep``): the item-faces the
grid's grip filter offers only at a creep, found in ``--items`` boxes of the default stream
(seed ``--seed``) for a policy of every face and a top-face-only one, each carried once by
the episode's executor; placed, dropped (suction lost) and the tool acceleration and
transport seconds of the carry, with Wilson 95 % intervals. Writes ``creep_trials.md``
and ``creep_trials.json``.
"""

from __future__ import annotations

import json
import time
from collections import Counter

import numpy as np
from common import markdown_table, parser, write


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--items", type=int, default=8000, help="stream items to search")
    p.add_argument("--trials", type=int, default=200, help="carries to run (at most)")
    args = p.parse_args()
    from step_sim.calibrate.creep import creep_plan, run_creep_trial
    from step_sim.stats import wilson

    found = creep_plan(args.items, args.trials, args.seed)
    t0 = time.time()
    runs = []
    for trial in found:
        runs.append(run_creep_trial(trial))
        print(json.dumps(runs[-1]), flush=True)
    wall = time.time() - t0
    n = len(runs)
    carried = [r for r in runs if r["carried"]]
    drops = sum(r["dropped"] for r in carried)
    placed = sum(r["placed"] for r in runs)

    def pct(k: int, total: int) -> str:
        ci = wilson(k, total).scaled(100)
        return f"{k} / {total} ({ci.value:.1f} % [{ci.lo:.1f}, {ci.hi:.1f}])"

    rows = []
    groups = Counter((r["face"], r["category"], r["mass_class"]) for r in runs)
    for (face, cat, cls), k in sorted(groups.items()):
        g = [r for r in runs if (r["face"], r["category"], r["mass_class"]) == (face, cat, cls)]
        ok = [r for r in g if r["placed"]]
        rows.append([face, cat, cls, k, sum(r["placed"] for r in g),
                     sum(r["dropped"] for r in g),
                     dict(Counter(r["outcome"] for r in g if not r["placed"])),
                     f"{np.mean([r['a_tool'] for r in ok]):.2f}" if ok else "-",
                     f"{np.mean([r['transport_s'] for r in ok]):.1f}" if ok else "-"])  # fmt: skip
    head = ["face", "surface", "mass class", "carries", "placed", "dropped", "other outcomes",
            "mean a_tool m/s^2", "mean transport s"]  # fmt: skip
    text = (f"# Creep carries in physics (the first {len(found)} item-faces offered only at a "
            f"creep in {args.items} stream items, seed {args.seed})\n\n"
            f"`python experiments/creep_trials.py --items {args.items} --trials {args.trials} "
            f"--seed {args.seed}`; {n} carries, {wall:.0f} s wall. Item-faces the grip filter "
            "offers only at a creep (no face of the policy's carried at the bottom rung's "
            "0.95 m/s^2; a policy of every face or of the top face), each carried once by "
            "the episode's executor (load rule on, planned for a creep) to a free-floor "
            "cell of the paper's grid. "
            "Surfaces: 0 smooth, 1 taped, 2 labeled.\n\n"
            f"- placed: {pct(placed, n)}\n- dropped (suction lost) of carried: "
            f"{pct(drops, len(carried))}\n\n" + markdown_table(head, rows))  # fmt: skip
    write(args.out, "creep_trials.md", text)
    data = {"items": args.items, "seed": args.seed, "found": len(found), "wall_s": wall,
            "runs": runs}  # fmt: skip
    write(args.out, "creep_trials.json", json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()

"""How low can an episode's assigned time go? The time end of the Pareto front, bounded.

Issue #12 asks for fronts whose time end reaches the paper's (k = 5: about 81 % in about
32 units, read off the paper's Pareto figure). This measures two things on the assigned
costs (paper Sec. "Time Costs": reorientation 0 / 1 / 2 / 2 / 3, surface 0 / 2 / 4):

* **Min-time greedy** (``reorient-time``, the registry's baseline, at buffer k): every step
  the cheapest valid item-face. Utilization, time, items placed and time per item, with
  95 % bootstrap intervals over episodes.
* **A lower bound for any policy** that places n items from a stream: after n picks the
  env has drawn n + k items and the n placed ones are among the first n + k - 1, so the
  time is at least the sum of the n smallest per-item floors (an item's cheapest face,
  ignoring whether it fits) among those n + k - 1. Per greedy episode at its own n, and as
  an expectation over fresh streams of the env's item sampler for n = 28 ... 36.

    python experiments/time_floor.py --episodes 100

Writes ``time_floor.md`` and ``time_floor.json``.
"""

from __future__ import annotations

import numpy as np
from common import markdown_table, parser, run_policy, write

from step_sim.files import write_json
from step_sim.packing.costs import ASSIGNED_REORIENT, ASSIGNED_SURFACE
from step_sim.packing.faces import FACES
from step_sim.packing.items import ItemSampler
from step_sim.stats import bootstrap_mean

PAPER_REORIENT_TIME_1 = (75.98, 36.08, 29.07)
"""Paper, Table "Comparison": ReorientTime-1 utilization %, time, items placed."""
PAPER_FRONT_END_5 = (81.0, 32.0)
"""The paper's k = 5 front at its time end, read off its Pareto figure (issue #12)."""
REORIENT = np.array([ASSIGNED_REORIENT[f] for f in FACES])
SURFACE = np.array(ASSIGNED_SURFACE)


def item_floor(surfaces: dict[str, int]) -> float:
    """The cheapest face of an item: its time if every face fitted."""
    return float((REORIENT + SURFACE[[surfaces[f] for f in FACES]]).min())


def bound_of(floors: np.ndarray, n: int, k: int) -> float:
    """The sum of the n smallest floors among the first n + k - 1 arrivals."""
    return float(np.sort(floors[: n + k - 1])[:n].sum())


def expected_bound(n: int, k: int, streams: int, seed: int) -> float:
    """:func:`bound_of` averaged over fresh streams of the env's item sampler."""
    rng = np.random.default_rng(seed)
    sampler = ItemSampler(1, 5, rng=rng, bin_size=(10, 10, 10))
    out = []
    for _ in range(streams):
        floors = np.array([item_floor(sampler.next().surfaces) for _ in range(n + k - 1)])
        out.append(bound_of(floors, n, k))
    return float(np.mean(out))


def main() -> None:
    ap = parser(__doc__)
    ap.add_argument("--streams", type=int, default=2000, help="fresh streams per expected bound")
    args = ap.parse_args()
    rows, data = [], {}
    for k in (1, 3, 5):
        recs = run_policy("reorient-time", k, (0.0, 1.0), args.episodes, args.seed)
        n = np.array([len(r["placements"]) for r in recs])
        t = np.array([r["total_time"] for r in recs])
        u = 100 * np.array([r["utilization"] for r in recs])
        bounds = [
            bound_of(np.array([item_floor(it["surfaces"]) for it in r["items"]]), len(r["placements"]), k)
            for r in recs
        ]  # fmt: skip
        row = {
            "util": bootstrap_mean(u, args.seed).to_json(2),
            "time": bootstrap_mean(t, args.seed).to_json(2),
            "items": bootstrap_mean(n, args.seed).to_json(2),
            "time_per_item": round(float(t.sum() / n.sum()), 3),
            "bound_at_own_n": bootstrap_mean(bounds, args.seed).to_json(2),
            "expected_bound": {
                int(m): round(expected_bound(int(m), k, args.streams, args.seed + m), 2)
                for m in range(28, 37, 2)
            },
        }
        data[k] = row

        def iv(d):
            return f"{d['value']:.2f} [{d['lo']:.2f}, {d['hi']:.2f}]"

        rows.append([f"min-time greedy, k = {k}", iv(row["util"]), iv(row["time"]),
                     iv(row["items"]), f"{row['time_per_item']:.3f}", iv(row["bound_at_own_n"]),
                     ", ".join(f"{m}: {b:.1f}" for m, b in row["expected_bound"].items())])  # fmt: skip
    header = ["rule", "util %", "time", "items placed", "time / item", "bound, own n",
              "expected bound by n"]  # fmt: skip
    u1, t1, n1 = PAPER_REORIENT_TIME_1
    u5, t5 = PAPER_FRONT_END_5
    text = (
        f"# The time end of the front, bounded ({args.episodes} episodes, seed {args.seed})\n\n"
        f"Command: `python experiments/time_floor.py --episodes {args.episodes} --seed "
        f"{args.seed}`. Assigned costs; intervals 95 % (bootstrap over episodes). 'bound': "
        "the least time any policy can take to place n items of the stream (the n cheapest "
        "item floors among the first n + k - 1 arrivals, fit ignored).\n\n"
        + markdown_table(header, rows)
        + f"\n\nPaper: ReorientTime-1 {u1} % in {t1} ({n1} items, {t1 / n1:.3f} per item); "
        f"the k = 5 front's time end about {u5:.0f} % in about {t5:.0f} (read off its figure).\n"
    )
    write(args.out, "time_floor.md", text)
    write_json(args.out / "time_floor.json", {str(k): v for k, v in data.items()})


if __name__ == "__main__":
    main()

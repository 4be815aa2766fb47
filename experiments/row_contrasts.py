"""Paired contrasts between physics rows: how much less measured time row A takes than row
B (in % of B's mean episode time) and how many utilization points A packs less, each with
a 95 % bootstrap interval over the pairs (episode i of every row has the same item stream,
policy seed and physics seed).

Each contrast is ``A:B``. With several ``--store`` directories (each played on its own
seed) the pairs of every store are pooled: a store contributes the episodes both rows
have there.

    python experiments/row_contrasts.py --store experiments/results/physics_runs_seed2 \\
        --pairs step-measured-slot-w75:step-assigned-w75,step-measured-slot-w75:step-measured-w75

Writes ``row_contrasts.md`` and ``row_contrasts.json`` under ``--out``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import physics_store as store
from common import markdown_table, write
from real_world_table import paired_in_order

from step_sim.files import check_writable_dir, write_json


def pairs_in(stores: list[Path], a: str, b: str, episodes: int) -> tuple[list, list]:
    """Records of rows ``a`` and ``b`` paired by (store, episode), pooled over stores."""
    ra, rb = [], []
    for s in stores:
        by_a = {r["sim"]["episode"]: r for r in store.load(s, a, episodes)}
        by_b = {r["sim"]["episode"]: r for r in store.load(s, b, episodes)}
        for i in sorted(by_a.keys() & by_b.keys()):
            ra.append(by_a[i])
            rb.append(by_b[i])
    return ra, rb


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--store", type=Path, action="append", required=True,
                    help="a store directory (repeat to pool stores of different seeds)")  # fmt: skip
    ap.add_argument("--pairs", required=True, help="comma-separated A:B row pairs")
    ap.add_argument("--episodes", type=int, default=20, help="episodes 0..N-1 of each store")
    ap.add_argument("--seed", type=int, default=0, help="bootstrap seed")
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    args = ap.parse_args()
    check_writable_dir(args.out, "--out")
    contrasts = []
    for pair in args.pairs.split(","):
        a, sep, b = pair.strip().partition(":")
        if not sep or a not in store.ROWS or b not in store.ROWS:
            raise SystemExit(f"pair {pair!r} must be A:B with rows from: {', '.join(store.ROWS)}")
        ra, rb = pairs_in(args.store, a, b, args.episodes)
        if not ra:
            raise SystemExit(f"no episode of {a} and {b} in common in {args.store}")
        contrasts.append({"a": a, "b": b, **paired_in_order(ra, rb, args.seed)})

    def iv(d):
        return f"{d['value']:.1f} [{d['lo']:.1f}, {d['hi']:.1f}]"

    rows = [[c["a"], c["b"], c["time_saved_pct"]["n"], iv(c["time_saved_pct"]),
             iv(c["util_lost_pts"])] for c in contrasts]  # fmt: skip
    cmd = " ".join(["python experiments/row_contrasts.py", *sys.argv[1:]])
    text = (f"# Paired contrasts between physics rows\n\nCommand: `{cmd}`; stores "
            f"{', '.join(f'`{s}`' for s in args.store)}; intervals 95 % (bootstrap over "
            "pairs).\n\n" + markdown_table(
                ["A", "B", "pairs", "A's time saved vs B %", "A's util lost vs B pts"], rows))  # fmt: skip
    write(args.out, "row_contrasts.md", text)
    write_json(args.out / "row_contrasts.json", contrasts)


if __name__ == "__main__":
    main()

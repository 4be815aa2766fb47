"""Replay chosen episodes of the physics store's rows at the current code, to check a fix
on the episodes where the cause it removes occurred (the store's own rows stay at the
commit they were played at).

    python experiments/replay_episodes.py reorient-space:1 step:3 --out experiments/results/physics_replays

Each record goes to ``<out>/<row>/e<index>.json`` with ``<out>/<row>/meta.json`` naming
the commit; a summary line per episode is printed (actions, on target, outcomes not
placed).
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import physics_store as store

from step_sim.bridge.play import play_record
from step_sim.files import read_json, write_json


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("episodes", nargs="+", help="ROW:INDEX pairs, e.g. step:3")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", type=Path, default=Path("experiments/results/physics_replays"))
    ap.add_argument("--bin", default="paper", help="packing bin of the store (step_sim.bins)")
    ap.add_argument("--creep", action="store_true", help="EpisodeSpec.cell_creep (round w5)")
    args = ap.parse_args()
    pairs = []
    for arg in args.episodes:
        row, _, idx = arg.partition(":")
        if row not in store.ROWS or not idx.isdigit():
            raise SystemExit(
                f"bad episode {arg!r}: ROW:INDEX with ROW one of {', '.join(store.ROWS)}"
            )
        pairs.append((row, int(idx)))
    for row, idx in pairs:
        rec = play_record(
            replace(store.row_spec(row, args.seed, bin=args.bin, creep=args.creep), index=idx)
        )
        write_json(store.episode_path(args.out, row, idx), rec)
        meta_path = args.out / row / "meta.json"
        meta = read_json(meta_path, "replay meta") if meta_path.exists() else {"episodes": {}}
        meta["episodes"][str(idx)] = {"commit": store.CODE_COMMIT, "table": store.table_hash()}
        write_json(meta_path, meta)
        acts = rec["sim"]["actions"]
        bad = [(a["item"], a["face"], a["outcome"]) for a in acts if a["outcome"] != "placed"]
        print(f"{row} e{idx}: {len(acts)} actions, {len(acts) - len(bad)} on target, "
              f"not placed {bad}", flush=True)  # fmt: skip


if __name__ == "__main__":
    main()

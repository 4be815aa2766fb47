"""Greedy evaluation curve of a training run: every kept snapshot (``policy_<update>.pt``,
config ``keep_every``) evaluated on held-out item streams, written as a CSV beside the
training logs (``results/logs/<run>_eval.csv``) for ``learning_curves.py``.

The training log's utilization is that of the behaviour policy (sampled actions, and the
teacher's in the DAgger mix), so it does not show what the greedy policy would do.

    .venv/bin/python experiments/eval_curve.py --run runs/step_contact --episodes 20
"""

from __future__ import annotations

import csv
from pathlib import Path

from common import RESULTS, parser, run_step, summary

from step_sim.files import atomic_writer


def main() -> None:
    p = parser(__doc__, episodes=20)
    p.add_argument("--run", required=True, type=Path, help="run directory with policy_*.pt")
    p.add_argument("--buffers", default="1,5")
    p.add_argument("--w-space", type=float, default=0.95)
    p.add_argument("--name", default=None, help="CSV stem (default: the run directory's name)")
    args = p.parse_args()
    from step_sim.rl.checkpoint import load_checkpoint

    snaps = sorted(args.run.glob("policy_*.pt"))
    if not snaps:
        raise SystemExit(f"no policy_*.pt snapshots in {args.run} (train with keep_every > 0)")
    w = (args.w_space, 1.0 - args.w_space)
    rows = []
    for path in snaps:
        counters = load_checkpoint(path)["counters"]
        row = {"update": counters["update"], "env_steps": counters["env_steps"],
               "wall_s": round(counters["wall"], 1)}  # fmt: skip
        for k in (int(b) for b in args.buffers.split(",")):
            s = summary(run_step(path, k, w, args.episodes, args.seed))
            row[f"util_k{k}"], row[f"time_k{k}"] = (
                round(s["util_mean"], 2),
                round(s["time_mean"], 2),
            )
        rows.append(row)
        print(row, flush=True)
    out = Path(args.out) / "logs" if args.out == RESULTS else Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    path = out / f"{args.name or args.run.name}_eval.csv"
    with atomic_writer(path, newline="") as f:
        writer = csv.DictWriter(f, list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()

"""Is the k = 1 key teacher a teacher for k > 1? Its fronts against a network's, on tuning
episodes.

The key teacher (``teacher`` with ``horizon=0, key_unit=teacher.KEY_UNIT``) scores every
item-face by the placement's key plus a time term. At k = 1 this compares one item's faces.
At k > 1 it compares keys of different items, which the placement never tuned for. This
sweeps both policies over the same few preferences, on the seeds of SeedSequence(999),
which the fronts never use, and reports each front's hypervolume (reference util 0.70,
time 70).

    python experiments/key_teacher_fronts.py --episodes 30 --buffers 3,5

Writes ``key_teacher_fronts.md`` and ``.json``.
"""

from __future__ import annotations

import numpy as np
from common import (
    CHECKPOINTS,
    TUNING_SEED,
    interval,
    markdown_table,
    parser,
    run_policy,
    run_step_prefs,
    with_interval,
    write,
)

from step_sim.files import write_json
from step_sim.rl.pareto import hypervolume
from step_sim.rl.teacher import KEY_UNIT

W_SPACE = (0.0, 0.5, 0.8, 0.9, 0.95, 0.97, 1.0)


def front(records_by_w: list[list[dict]]) -> list[dict]:
    return [{"util": interval([100 * r["utilization"] for r in recs]),
             "time": interval([r["total_time"] for r in recs])} for recs in records_by_w]  # fmt: skip


def _hv(points: list[dict]) -> float:
    u = np.array([p["util"]["mean"] for p in points]) / 100
    return hypervolume(u, np.array([p["time"]["mean"] for p in points]))


def main() -> None:
    p = parser(__doc__, episodes=30)
    p.add_argument("--buffers", default="3,5")
    p.add_argument("--checkpoint", default=str(CHECKPOINTS / "step_margin_k1.pt"))
    p.add_argument("--placement", default="cem-fits")
    args = p.parse_args()
    prefs = [(w, 1 - w) for w in W_SPACE]
    rows, out = [], {"seed": TUNING_SEED, "episodes": args.episodes, "w_space": W_SPACE}
    for k in [int(b) for b in args.buffers.split(",")]:
        key_teacher = {"horizon": 0, "key_unit": KEY_UNIT}
        teacher = front([run_policy("teacher", k, w, args.episodes, TUNING_SEED,
                                    policy_options=key_teacher, placement=args.placement)
                         for w in prefs])  # fmt: skip
        net = front(run_step_prefs(args.checkpoint, k, prefs, args.episodes, TUNING_SEED,
                                   placement=args.placement))  # fmt: skip
        for name, pts in (("key teacher", teacher), ("network", net)):
            rows.append([f"k = {k}", name, f"{_hv(pts):.2f}",
                         "; ".join(f"{w:g}: {with_interval(q['util'])} / {q['time']['mean']:.1f}"
                                   for w, q in zip(W_SPACE, pts, strict=True))])  # fmt: skip
        out[f"k{k}"] = {"teacher": teacher, "network": net,
                        "teacher_hv": _hv(teacher), "network_hv": _hv(net)}  # fmt: skip
    head = (f"# The key teacher at k > 1 ({args.episodes} tuning episodes, seeds of "
            f"SeedSequence({TUNING_SEED}), placement {args.placement})\n\nCommand: `python "
            f"experiments/key_teacher_fronts.py --episodes {args.episodes} --buffers "
            f"{args.buffers}`; network `{args.checkpoint.split('/')[-1]}`. Assigned costs; "
            "util with 95 % bootstrap intervals.\n\n")  # fmt: skip
    table = markdown_table(["buffer", "policy", "hypervolume", "w_space: util % / time"], rows)
    path = write(args.out, "key_teacher_fronts.md", head + table)
    write_json(path.with_suffix(".json"), out)


if __name__ == "__main__":
    main()

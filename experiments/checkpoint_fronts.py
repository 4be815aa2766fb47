"""Checkpoints compared by the hypervolume of their fronts, on tuning episodes.

An ablation by hypervolume (issue #12): each checkpoint is swept over the Pareto sweep's
preferences (``pareto_fronts.py``'s 21 uniform plus its extra ones) at the given buffer
sizes, on the seeds of SeedSequence(999), which the fronts of ``pareto_fronts.py`` never
use, so choosing among these checkpoints does not touch the evaluation seeds. Each row
gives the hypervolume (reference util 0.70, time 70) with its 95 % bootstrap interval and
the paired difference to the first checkpoint's (the same episodes at every preference).

    python experiments/checkpoint_fronts.py --buffers 1 --episodes 30 --tag moppo_k1 \\
        assets/checkpoints/step_margin_k1.pt runs/moppo_k1_anchor/policy.pt

Writes ``checkpoint_fronts_<tag>.md`` and ``.json`` (and each sweep's folder under
``<out>/checkpoint_fronts_<tag>/``).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from common import (
    SWEEP_EXTRA_W,
    TUNING_SEED,
    markdown_table,
    parser,
    shown,
    sweep_checkpoint,
    write,
)

from step_sim.files import write_json
from step_sim.rl.pareto import hypervolume_difference_interval
from step_sim.rl.sweep import EPISODES_FILE


def _arrays(episodes: dict) -> tuple[np.ndarray, np.ndarray]:
    return np.array(episodes["utilization"]), np.array(episodes["total_time"])


def main() -> None:
    p = parser(__doc__, episodes=30)
    p.add_argument("checkpoints", nargs="+", type=Path, help="the first is the reference")
    p.add_argument("--buffers", default="1")
    p.add_argument("--placement", default="cem-fits")
    p.add_argument("--tag", required=True, help="names the output files")
    args = p.parse_args()
    folder = args.out / f"checkpoint_fronts_{args.tag}"
    rows, out = [], {"seed": TUNING_SEED, "episodes": args.episodes, "rows": []}
    for k in [int(b) for b in args.buffers.split(",")]:
        sweeps = []
        for i, ckpt in enumerate(args.checkpoints):
            sweep_dir = folder / f"{i:02d}_k{k}"
            res = sweep_checkpoint(ckpt, k, args.episodes, sweep_dir, seed=TUNING_SEED,
                                   placement=args.placement, extra=SWEEP_EXTRA_W)  # fmt: skip
            sweeps.append(json.loads((sweep_dir / EPISODES_FILE).read_text()))
            d = hypervolume_difference_interval(_arrays(sweeps[0]), _arrays(sweeps[-1]))
            rows.append([f"k = {k}", f"`{shown(ckpt)}`",
                         f"{res['hypervolume']:.2f} [{res['hypervolume_low']:.2f}, "
                         f"{res['hypervolume_high']:.2f}]",
                         "-" if i == 0 else f"{d.value:+.2f} [{d.lo:+.2f}, {d.hi:+.2f}]"])  # fmt: skip
            out["rows"].append({"buffer": k, "checkpoint": shown(ckpt),
                                "hypervolume": res["hypervolume"],
                                "hypervolume_low": res["hypervolume_low"],
                                "hypervolume_high": res["hypervolume_high"],
                                "minus_first": [d.value, d.lo, d.hi]})  # fmt: skip
    head = (f"# Checkpoints by hypervolume ({args.episodes} tuning episodes per preference, "
            f"seeds of SeedSequence({TUNING_SEED}), placement {args.placement})\n\n"
            f"Command: `python experiments/checkpoint_fronts.py --buffers {args.buffers} "
            f"--episodes {args.episodes} --tag {args.tag} "
            + " ".join(shown(c) for c in args.checkpoints) + "`. Assigned costs; 21 uniform "
            f"preferences plus {', '.join(map(str, SWEEP_EXTRA_W))}; intervals 95 % (bootstrap "
            "over episodes, paired for the difference).\n\n")  # fmt: skip
    table = markdown_table(["front", "checkpoint", "hypervolume", "minus the first"], rows)
    path = write(args.out, f"checkpoint_fronts_{args.tag}.md", head + table + "\n")
    write_json(path.with_suffix(".json"), out)
    print(path)


if __name__ == "__main__":
    main()

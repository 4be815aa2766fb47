"""`step-sim pareto --checkpoint PATH --buffer K --episodes N --out DIR`: sweep >= 21
preferences, write pareto.csv, pareto.png and the hypervolume (JSON)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from step_sim.commands._packing_args import add_bin_arg
from step_sim.episode_checks import PLACEMENT_CHOICES


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("pareto", help="preference sweep of a STEP checkpoint: front + hypervolume")
    p.add_argument(
        "--checkpoint", default=None, help="STEP checkpoint (default: shipped step_k5.pt)"
    )
    p.add_argument("--buffer", type=int, default=5, help="buffer size k")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--points", type=int, default=21, help="preferences on the simplex (>= 2)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--extra-w", default="", metavar="W,W,...",
                   help="extra w_space values added to the sweep (e.g. 0.97,0.98,0.99)")  # fmt: skip
    p.add_argument("--cost-model", default="assigned")
    p.add_argument(
        "--placement",
        default=None,
        choices=PLACEMENT_CHOICES,
        help="placement module (default: the one the checkpoint was trained with)",
    )
    p.add_argument(
        "--end-rule",
        default="none-fits",
        help="when an episode ends: none-fits (nothing in the buffer fits) or "
        "head-fits-nowhere (the oldest buffer item fits nowhere; the paper's episode ends)",
    )
    p.add_argument("--out", required=True, type=Path)
    add_bin_arg(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.episode_sweeps import pareto_sweep
    from step_sim.episodes import EpisodeSpec
    from step_sim.files import check_writable_dir

    check_writable_dir(args.out, "--out")
    spec = EpisodeSpec(policy="step", checkpoint=args.checkpoint, buffer_size=args.buffer,
                       seed=args.seed, cost_model=args.cost_model, placement=args.placement,
                       end_rule=args.end_rule, bin=args.bin)  # fmt: skip
    result = pareto_sweep(
        spec, args.episodes, args.out, points=args.points,
        extra=tuple(float(w) for w in args.extra_w.split(",") if w),
    )  # fmt: skip
    print(json.dumps(result, indent=2))
    return 0

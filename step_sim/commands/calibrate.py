"""`step-sim calibrate`: measure the time-cost table in physics (step-sim.costs/1)."""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.commands._ray import add_ray_argument


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("calibrate", help="measure per-face/category action times in the cell")
    p.add_argument("--trials", type=int, default=3, help="trials per face x category x level")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=Path("assets/costs/measured.json"))
    p.add_argument("--workers", type=int, default=2, help="parallel worker processes")
    add_ray_argument(p, "the trials as Ray tasks")
    p.add_argument(
        "--levels",
        default="0,2,4",
        help="starting speed levels to try, comma separated (0 = fastest)",
    )
    p.add_argument(
        "--from-trials",
        type=Path,
        default=None,
        help="re-aggregate a saved *_trials.json into --out (no physics)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.calibrate import calibrate, rebuild, write_outputs
    from step_sim.control.speed import speed_level
    from step_sim.errors import ConfigError
    from step_sim.files import check_writable

    check_writable(args.out, "--out")
    if args.from_trials is not None:
        paths = rebuild(args.from_trials, args.out)
        print("rebuilt " + ", ".join(str(p) for p in paths))
        return 0
    try:
        levels = tuple(int(v) for v in args.levels.split(","))
    except ValueError:
        raise ConfigError(f"--levels {args.levels!r} must be integers like 0,2,4") from None
    for lv in levels:
        speed_level(lv)  # range check with the standard message
    if args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    table, results, wall = calibrate(args.trials, args.seed, args.workers, levels, ray=args.ray)
    paths = write_outputs(table, results, args.out)
    print(f"{len(results)} trials in {wall:.0f} s; wrote " + ", ".join(str(p) for p in paths))
    return 0

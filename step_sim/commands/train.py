"""`step-sim train --config NAME [--set key=value ...] --out DIR [--resume DIR]`."""

from __future__ import annotations

import argparse
import json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a STEP policy (BC warm start + MOPPO)")
    p.add_argument("--config", default="step-cpu", help="named config (step_sim.rl.configs)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config field (model.<field> for the network)")  # fmt: skip
    p.add_argument("--out", required=True, help="run directory (log.csv, last.pt, policy.pt)")
    p.add_argument("--resume", default=None, help="continue the run in this directory")
    p.add_argument("--restart-episodes", action="store_true",
                   help="on --resume, start fresh episodes instead of restoring the envs")  # fmt: skip
    p.add_argument("--updates", type=int, default=None, help="stop after this many updates")
    p.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.rl.configs import apply_overrides, config_to_dict, get_config
    from step_sim.rl.train import Trainer, resume_config

    cfg = resume_config(args.resume) if args.resume else get_config(args.config)
    apply_overrides(cfg, args.set)
    trainer = Trainer(cfg, args.out, resume=args.resume, restart_episodes=args.restart_episodes)
    (trainer.out / "config.json").write_text(json.dumps(config_to_dict(cfg), indent=2) + "\n")
    try:
        rows = trainer.run(progress=not args.no_progress, stop_after=args.updates)
    finally:
        trainer.close()
    if rows:
        last = rows[-1]
        print(json.dumps({k: last[k] for k in ("update", "phase", "env_steps", "util_mean",
                                               "time_mean", "wall_s")}))  # fmt: skip
    return 0

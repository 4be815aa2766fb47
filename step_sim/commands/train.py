"""`step-sim train --config NAME [--set key=value ...] --out DIR [--resume DIR | --overwrite]`.

A run folder holds one run. ``--out`` into a folder that already holds files is refused
unless ``--resume`` continues the run there, or ``--overwrite`` starts over after moving
the old run aside to ``DIR.old-N`` (nothing is deleted). The config (named config, then
``--set`` overrides) is range-checked and the cost model and output folder are checked
before any worker starts.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from step_sim.commands._ray import add_ray_argument
from step_sim.errors import ConfigError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("train", help="train a STEP policy (BC warm start + MOPPO)")
    p.add_argument("--config", default="step-cpu", help="named config (step_sim.rl.configs)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a config field (model.<field> for the network)")  # fmt: skip
    p.add_argument("--out", required=True, type=Path,
                   help="run directory (log.csv, last.pt, policy.pt)")  # fmt: skip
    p.add_argument("--resume", default=None, type=Path, help="continue the run in this directory")
    p.add_argument("--overwrite", action="store_true",
                   help="start over in a non-empty --out (the old run is moved to OUT.old-N)")  # fmt: skip
    p.add_argument("--restart-episodes", action="store_true",
                   help="on --resume, start fresh episodes instead of restoring the envs")  # fmt: skip
    p.add_argument("--updates", type=int, default=None, help="stop after this many updates")
    p.add_argument("--no-progress", action="store_true", help="no tqdm bar")
    add_ray_argument(p, "the env workers as Ray actors")
    p.set_defaults(func=run)


def prepare_out(out: Path, resume: Path | None, overwrite: bool) -> Path | None:
    """Check ``--out`` before work starts; returns where an old run was moved (or None)."""
    from step_sim.files import check_writable_dir

    if resume is not None and overwrite:
        raise ConfigError("--resume and --overwrite exclude each other: continue or start over")
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out {str(out)!r} is a file; expected a run folder")
    busy = out.is_dir() and any(out.iterdir())
    same = resume is not None and out.resolve() == resume.resolve()
    if busy and not same and not overwrite:
        raise ConfigError(
            f"--out {str(out)!r} already holds a run; pass --resume {out} to continue it "
            "or --overwrite to start over (the old run is moved aside)"
        )
    check_writable_dir(out.parent if not out.exists() else out, "--out")
    if busy and overwrite:
        n = 1
        while out.with_name(f"{out.name}.old-{n}").exists():
            n += 1
        moved = out.rename(out.with_name(f"{out.name}.old-{n}"))
        return moved
    return None


def build_config(args: argparse.Namespace):
    """The run's config: the named config (for a resumed STEP run, the one in its
    checkpoint), then the ``--set`` overrides, through the one parser of both learners
    (:func:`step_sim.rl.overrides.apply_overrides`: an unknown key is a ConfigError that
    lists the allowed ones)."""
    from step_sim.packing.placement_cem import CONFIGS as CEM_CONFIGS
    from step_sim.rl.checkpoint import resume_config
    from step_sim.rl.configs import get_config
    from step_sim.rl.gopt_configs import CONFIGS as PLACEMENT_CONFIGS
    from step_sim.rl.overrides import apply_overrides

    if args.config in CEM_CONFIGS:
        cfg = CEM_CONFIGS[args.config]()
    elif args.config in PLACEMENT_CONFIGS:
        cfg = PLACEMENT_CONFIGS[args.config]()
    elif args.resume:
        cfg = resume_config(args.resume)
    else:
        cfg = get_config(args.config)
    return apply_overrides(cfg, args.set)


def start_in_place(args: argparse.Namespace, learner: str, check=None):
    """The config of a learner that resumes in its own folder (``--resume`` must equal
    ``--out``), checked by ``check`` before ``--out`` is prepared (an old run moved aside)."""
    if args.resume is not None and args.resume.resolve() != args.out.resolve():
        raise ConfigError(f"{learner} resumes in place: --resume must equal --out")
    cfg = build_config(args)
    if check is not None:
        check(cfg)
    moved = prepare_out(args.out, args.resume, args.overwrite)
    if moved is not None:
        print(f"moved the old run in {args.out} to {moved}")
    return cfg


def run_placement(args: argparse.Namespace, gopt_train) -> int:
    """The placement learner (``--config gopt-*``): same --set, --out and --resume rules."""
    if args.ray is not None or args.restart_episodes or args.updates is not None:
        raise ConfigError("--ray, --restart-episodes and --updates are STEP options; "
                          "the placement learner stops at ppo_updates or max_minutes")  # fmt: skip
    cfg = start_in_place(args, "the placement learner")
    print(gopt_train.train(cfg, args.out, resume=args.resume is not None))
    return 0


def run_cem(args: argparse.Namespace) -> int:
    """The linear placement's CEM (``--config placement-cem``): same --set, --out, --resume."""
    from step_sim.packing.placement_cem import tune

    if args.ray is not None or args.restart_episodes:
        raise ConfigError("--ray and --restart-episodes are STEP options; the CEM runs on "
                          "this machine's cores and resumes its own draws")  # fmt: skip
    cfg = start_in_place(args, "the CEM", check=lambda cfg: cfg.check())
    print(tune(cfg, args.out, resume=args.resume is not None, stop_after=args.updates))
    return 0


def run(args: argparse.Namespace) -> int:
    from step_sim.files import write_json
    from step_sim.packing import make_cost_model
    from step_sim.rl.train import Trainer
    from step_sim.rl.train_config import check_config, config_to_dict

    if args.updates is not None and args.updates < 1:
        raise ConfigError(f"--updates {args.updates} must be >= 1")
    from step_sim.packing.placement_cem import CONFIGS as CEM_CONFIGS
    from step_sim.rl import gopt_train
    from step_sim.rl.gopt_configs import CONFIGS as PLACEMENT_CONFIGS

    if args.config in CEM_CONFIGS:
        return run_cem(args)
    if args.config in PLACEMENT_CONFIGS:
        return run_placement(args, gopt_train)
    cfg = build_config(args)
    check_config(cfg)
    make_cost_model(cfg.cost_model)  # a missing or bad table fails here, not in a worker
    moved = prepare_out(args.out, args.resume, args.overwrite)
    if moved is not None:
        print(f"moved the old run in {args.out} to {moved}")
    make_vec = None
    if args.ray is not None:
        from step_sim.distributed import RayVecEnv, connect

        connect(args.ray, num_cpus=max(1, cfg.workers) if args.ray == "local" else None)

        def make_vec(kwargs, num_envs, workers):
            return RayVecEnv(kwargs, num_envs, max(1, workers), args.ray)

    trainer = Trainer(
        cfg, args.out, resume=args.resume, restart_episodes=args.restart_episodes, make_vec=make_vec
    )
    try:
        write_json(trainer.out / "config.json", config_to_dict(cfg))
        rows = trainer.run(progress=not args.no_progress, stop_after=args.updates)
    finally:
        trainer.close()
    if rows:
        last = rows[-1]
        keys = ("update", "phase", "env_steps", "util_mean", "time_mean", "wall_s")
        summary = {k: None if isinstance(last[k], float) and math.isnan(last[k]) else last[k]
                   for k in keys}  # fmt: skip
        import json

        print(json.dumps(summary, allow_nan=False))
    return 0

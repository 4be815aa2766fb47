"""`step-sim evaluate`: N seeded episodes of a policy, printed as a paper-style table row."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from step_sim.commands._packing_args import add_policy_args, episode_spec
from step_sim.commands._ray import add_ray_argument
from step_sim.episodes import checkpoint_ref
from step_sim.errors import ConfigError
from step_sim.files import check_writable, check_writable_dir, write_json


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("evaluate", help="evaluate a policy over seeded episodes")
    add_policy_args(p)
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--records", type=Path, default=None, help="write all records to this folder")
    p.add_argument("--json", type=Path, default=None, help="write the summary JSON here")
    p.add_argument("--name", default=None, help="row label (default: policy-k)")
    p.add_argument(
        "--sim", action="store_true", help="closed-loop physics episodes (a physics row)"
    )
    p.add_argument("--task", default=None, help="physics task (with --sim; default pack_buffer3)")
    p.add_argument("--workers", type=int, default=1, help="parallel episode processes (--sim)")
    add_ray_argument(p, "the episodes as Ray tasks (--sim)")
    p.add_argument("--video-dir", type=Path, default=None, help="an mp4 per episode (--sim)")
    p.add_argument("--max-items", type=int, default=None, help="actions per episode (--sim)")
    p.add_argument(
        "--resume",
        action="store_true",
        help="go on from the finished episodes of an interrupted run with these inputs "
        "(--sim with --records: the run's .partial folder there)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tqdm import tqdm

    from step_sim.packing import write_record
    from step_sim.packing.metrics import TABLE_HEADER, summarize, table_row

    if args.sim:
        from step_sim.commands.evaluate_sim import run_sim

        return run_sim(args)
    if (
        args.task
        or args.video_dir
        or args.max_items is not None
        or args.workers != 1
        or args.ray is not None
        or args.resume
    ):
        raise ConfigError(
            "--task, --workers, --ray, --video-dir, --max-items and --resume need --sim"
        )
    if args.episodes < 1:
        raise ConfigError(f"--episodes {args.episodes} must be >= 1")
    if args.records is not None:
        check_writable_dir(args.records, "--records")
    if args.json is not None:
        check_writable(args.json, "--json")
    spec = episode_spec(args)
    episode = spec.build()
    env = episode.env
    with tqdm(
        total=args.episodes, desc=f"{spec.policy} k={spec.k}", unit="ep", file=sys.stderr
    ) as bar:
        records = episode.play_run(args.episodes, on_episode=lambda _: bar.update())
    if spec.checkpoint is not None:
        ckpt = checkpoint_ref(spec.checkpoint)
        for rec in records:
            rec["checkpoint"] = ckpt
    summary = summarize(records)
    name = args.name or f"{args.policy}-{args.buffer}"
    summary.update(
        name=name,
        policy=args.policy,
        buffer=args.buffer,
        seed=args.seed,
        preference=list(args.preference),
        cost_model=env.cost_model.describe(),
        placement=env.placement.name,
    )
    if args.simulations is not None:
        summary["simulations"] = args.simulations
    print(TABLE_HEADER)
    print(table_row(name, summary))
    if args.records is not None:
        path = args.records / f"{spec.stem(env.placement.name, args.episodes)}.json"
        write_record(path, records)
        print(f"wrote {len(records)} records to {path}")
    if args.json is not None:
        write_json(args.json, summary)
    return 0

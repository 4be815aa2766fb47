"""`step-sim episode`: play one episode, write its record JSON and a PNG of the packed bin.

With ``--sim`` the episode runs in the MuJoCo cell in closed loop
(``step_sim.bridge.closed_loop``, from an ``EpisodeSpec``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.commands._packing_args import add_policy_args, episode_spec
from step_sim.episodes import checkpoint_ref
from step_sim.errors import ConfigError
from step_sim.files import check_writable, check_writable_dir


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("episode", help="play one episode; write record JSON + PNG")
    add_policy_args(p)
    p.add_argument("--out", type=Path, default=Path("out/episode"), help="output folder")
    p.add_argument("--sim", action="store_true", help="execute in the physics cell")
    p.add_argument("--task", default=None, help="physics task name (with --sim)")
    p.add_argument("--video", type=Path, default=None, help="MP4 of the physics run (with --sim)")
    p.add_argument(
        "--max-items",
        type=int,
        default=None,
        help="execute at most N item-face actions (with --sim; closed loop: a box that did "
        "not end on target becomes an obstacle or leaves the cell, and counts as an action)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    check_writable_dir(args.out, "--out")
    if args.video is not None:
        check_writable(args.video, "--video")
    if args.sim:
        from step_sim.commands._physics import physics_spec, play_and_write

        play_and_write(physics_spec(args, video=args.video), args.out)
        return 0
    if args.task is not None or args.video is not None or args.max_items is not None:
        raise ConfigError("--task, --video and --max-items need --sim")
    from step_sim.packing import write_record
    from step_sim.packing.render import render_record_png

    spec = episode_spec(args)
    episode = spec.build()
    rec = episode.play_grid()
    if spec.checkpoint is not None:
        rec["checkpoint"] = checkpoint_ref(spec.checkpoint)
    stem = spec.stem(episode.env.placement.name)
    write_record(args.out / f"{stem}.json", rec)
    png = render_record_png(rec, args.out / f"{stem}.png")
    print(
        f"{args.policy} k={args.buffer} seed={args.seed}: {len(rec['placements'])} items, "
        f"util {100 * rec['utilization']:.2f}%, time {rec['total_time']:.2f}"
    )
    print(f"wrote {args.out / (stem + '.json')} and {png}")
    return 0

"""`step-sim render --task NAME --seconds S --out FILE.mp4`: headless video of the cell.

Runs the scripted showcase (pick from conveyor slot 0, place in the bin, repeat) and
records a named camera with EGL; mp4 via imageio-ffmpeg.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


class _Done(Exception):
    pass


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("render", help="render an mp4 of a MuJoCo cell task")
    p.add_argument("--task", default="pack_buffer3", help="registered task name")
    p.add_argument("--seconds", type=float, default=10.0, help="simulated seconds to record")
    p.add_argument("--out", type=Path, required=True, help="output .mp4")
    p.add_argument("--camera", default="overview", help="overview | bin_top | gripper")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--fps", type=float, default=20.0)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--boxes", type=int, default=12, help="boxes in the stream")
    p.set_defaults(func=run)


MAX_SECONDS = 3600.0
"""Longest video, in simulated seconds."""
FPS = (1.0, 120.0)
"""Frame rates the mp4 writer takes (ffmpeg refuses a rate near zero)."""
SIZE = (16, 4096)
"""Frame width and height range (px)."""


def check_args(args: argparse.Namespace) -> None:
    """Range-check every number before the cell is built (one-line ConfigErrors; NaN
    never passes, so ``--seconds nan`` cannot run without bound)."""
    from step_sim.checks import integer, number
    from step_sim.errors import ConfigError

    number(args.seconds, "--seconds", 0.0, MAX_SECONDS, lo_open=True)
    number(args.fps, "--fps", *FPS)
    integer(args.width, "--width", *SIZE)
    integer(args.height, "--height", *SIZE)
    integer(args.boxes, "--boxes", 1)
    if args.out.suffix.lower() != ".mp4":
        raise ConfigError(f"--out must end in .mp4, got {args.out}")


def run(args: argparse.Namespace) -> int:
    from step_sim import sim
    from step_sim.bridge.setup import stream_specs
    from step_sim.files import check_writable
    from step_sim.sim.render import VideoWriter, camera_id, render_frame
    from step_sim.sim.showcase import SPOTS, pick_and_place

    check_args(args)
    check_writable(args.out, "--out")
    env = sim.load(args.task, seed=args.seed, specs=stream_specs(args.seed, args.boxes))
    env.reset()
    task, physics = env.task, env.physics
    camera_id(physics, args.camera)  # fail early on a bad camera name
    every = max(1, round(1.0 / (args.fps * physics.model.opt.timestep)))
    counter = {"steps": 0, "placed": 0}
    stack = [0.0] * len(SPOTS)  # height already filled at each drop spot
    with VideoWriter(args.out, fps=args.fps) as video:

        def on_step() -> None:
            counter["steps"] += 1
            if counter["steps"] % every == 0:
                video.add(render_frame(physics, args.camera, args.width, args.height))
            if physics.data.time >= args.seconds:
                raise _Done

        video.add(render_frame(physics, args.camera, args.width, args.height))
        try:
            for n in range(10_000):
                if task.slots[0] is None:
                    while True:
                        task.step(physics, 1)
                        on_step()
                k = n % len(SPOTS)
                h = task.boxes[task.slots[0]].spec.size_m[2] + 0.004
                if pick_and_place(task, physics, on_step, SPOTS[k], stack[k]):
                    counter["placed"] += 1
                    stack[k] += h
        except _Done:
            pass
        frames = video.frames
    print(
        json.dumps(
            {
                "out": str(args.out),
                "frames": frames,
                "sim_seconds": round(physics.data.time, 3),
                "boxes_placed": counter["placed"],
                "camera": args.camera,
            }
        )
    )
    return 0

"""`step-sim reach-map [--bin NAME] [--out DIR] [--task NAME]`: the cell's collision-aware
reach map.

Builds the registered cell laid out for the bin (``step_sim.bins``: ``whole`` by default,
or ``paper``; one placeholder box; kinematics and collision detection only, no stepping),
checks every grid cell and conveyor slot with a tool-down descent
(:func:`step_sim.sim.reach_map.collision_reach_map`) and writes ``reach_map.json`` and
``reach_map.png`` into ``--out`` (default and shipped: ``assets/reach/<bin>/``).
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("reach-map", help="write the cell's collision-aware reach map")
    p.add_argument("--bin", default="whole", help="packing bin (step_sim.bins.BINS)")
    p.add_argument("--out", type=Path, default=None,
                   help="folder for reach_map.json and reach_map.png (assets/reach/<bin>)")  # fmt: skip
    p.add_argument("--task", default="pack_buffer3", help="registered cell (its belt slots)")
    p.set_defaults(func=run)


def write_reach_map(rmap: dict, folder: Path) -> tuple[Path, Path]:
    """``reach_map.json`` and ``reach_map.png`` in ``folder``."""
    from step_sim.files import save_figure, write_json
    from step_sim.sim.reach_map import plot

    folder = Path(folder)
    js = write_json(folder / "reach_map.json", rmap)
    png = save_figure(plot(rmap), folder / "reach_map.png", dpi=110)
    return js, png


def run(args: argparse.Namespace) -> int:
    from step_sim.bins import grid_bin
    from step_sim.errors import unknown_name
    from step_sim.files import check_writable_dir
    from step_sim.sim.boxes import BoxSpec
    from step_sim.sim.layout import layout_for
    from step_sim.sim.reach_map import collision_reach_map
    from step_sim.sim.registry import TASKS, load

    if args.task not in TASKS:
        raise unknown_name("task", args.task, TASKS)
    grid_bin(args.bin)
    out = args.out if args.out is not None else Path("assets/reach") / args.bin
    check_writable_dir(out, "--out")
    layout = layout_for(args.bin)
    env = load(args.task, 0, specs=[BoxSpec(0, (1, 1, 1))], layout=layout)
    env.reset()
    rmap = collision_reach_map(env, layout, TASKS[args.task].buffer_size)
    js, png = write_reach_map(rmap, out)
    print(
        f"bin {args.bin}: unreachable cells {len(rmap['unreachable_cells'])}, kept out "
        f"{len(rmap['kept_out_cells'])}, slots {rmap['unreachable_slots']}; wrote {js} and {png}"
    )
    return 0

"""The join of the grid packing core and the physics cell.

Grid <-> physical pose: a grid placement (position = front-left-bottom cell, size =
placed size in cells, face, rotated) maps to the bin frame through the cell's own
``bin.placement_center`` and to an orientation with the grasped face on top
(:func:`step_sim.control.executor.target_rotation`).

:func:`run_physics_episode` plays one episode: the packing policy chooses every
item-face action on the grid env (its decisions do not depend on physics, so the grid
episode is played first and gives the item stream the cell is built for); then the arm
executes the placements in order in MuJoCo, measuring each action. The record is the
grid record (schema step-sim.episode/1) whose placements' ``time_cost`` are the measured
``total_s`` (cost model "measured"), plus ``"sim"`` extras (DESIGN.md).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError, SimulationError

DEFAULT_TASK = "pack_buffer3"
BELT_WAIT_S = 1.5
"""Seconds the arm waits after a pick for the belt (runs 1 s after a feed) to settle."""


def placement_target(task, placement: dict, dims) -> tuple[np.ndarray, np.ndarray, float]:
    """(box centre, box rotation, transit clearance z) in the world for a grid placement."""
    from step_sim.control.executor import target_rotation

    R = target_rotation(np.eye(3), placement["face"], bool(placement["rotated"]))
    size = np.asarray(placement["size"], float)
    if not np.allclose(np.abs(R) @ np.asarray(dims, float), size):
        raise SimulationError(
            f"placement size {placement['size']} does not match item dims {dims} "
            f"for face {placement['face']} (rotated={placement['rotated']})"
        )
    centre = np.asarray(task.bin.placement_center(placement["position"], size), float)
    wall_top = float(task.bin.origin[2] + task.bin.inner[2])
    return centre, R, wall_top


def start_levels(cost_model: str | None) -> dict[tuple[str, int], int]:
    """(face, surface category) -> the speed level to start an action at.

    A calibrated table states, per face and category, the level that is fastest on average
    once retries are counted (``speed_level``): starting there is the point of calibrating.
    With the assigned cost model there is no measurement, so every action starts at the
    fastest level (0) and retries walk down the ladder.
    """
    if cost_model in (None, "assigned"):
        return {}
    from step_sim.commands._packing_args import cost_model_spec
    from step_sim.packing import FACES, make_cost_model

    table = make_cost_model(cost_model_spec(cost_model))
    levels = {}
    for face in FACES:
        for cat in range(3):
            level = table.data["faces"][face][str(cat)].get("speed_level")
            if level is not None:
                levels[(face, cat)] = int(level)
    return levels


def grid_episode(args: argparse.Namespace, buffer_size: int) -> dict:
    """Play the grid episode with the chosen policy; returns its record."""
    from step_sim.commands._packing_args import build, episode_seeds, run_episode

    grid_args = argparse.Namespace(**vars(args))
    grid_args.buffer = buffer_size
    for key, default in (("simulations", None), ("variable_share", None), ("checkpoint", None)):
        if not hasattr(grid_args, key):
            setattr(grid_args, key, default)
    env, policy = build(grid_args)
    ((env_seed, rng),) = episode_seeds(args.seed, 1)
    return run_episode(env, policy, env_seed, rng, args.preference)


def run_physics_episode(args: argparse.Namespace) -> int:
    """`step-sim episode --sim`: grid decisions executed and timed in the MuJoCo cell."""
    from step_sim import sim
    from step_sim.control.executor import Executor, PlaceTarget
    from step_sim.control.physics_cell import task_cell
    from step_sim.packing import Item, write_record

    task_name = args.task or DEFAULT_TASK
    if task_name not in sim.TASKS:
        from step_sim.errors import unknown_name

        raise unknown_name("task", task_name, sim.TASKS)
    k = sim.TASKS[task_name].buffer_size
    if getattr(args, "buffer", k) not in (None, k):
        print(
            f"note: task {task_name} has a buffer of {k}; using k={k} (not --buffer {args.buffer})"
        )
    max_items = getattr(args, "max_items", None)
    t_wall = time.time()
    rec = grid_episode(args, k)
    if max_items is not None:
        rec = truncate_record(rec, int(max_items))
    items = [Item(int(it["id"]), tuple(it["dims"]), dict(it["surfaces"])) for it in rec["items"]]
    env = sim.load(task_name, args.seed, items=items)
    env.reset()
    task, physics = env.task, env.physics
    cell = task_cell(env)
    video = _video(args, cell, physics)
    executor = Executor(cell)
    index = {int(b.spec.item_id): i for i, b in enumerate(task.boxes)}
    dims = {int(it["id"]): tuple(it["dims"]) for it in rec["items"]}
    surfaces = {int(it["id"]): dict(it["surfaces"]) for it in rec["items"]}
    levels = start_levels(getattr(args, "cost_model", None))
    actions = []
    try:
        for p in rec["placements"]:
            box = index[int(p["item"])]
            if box not in task.slots:
                raise SimulationError(
                    f"item {p['item']} is not on the conveyor (slots {task.slots})"
                )
            slot = task.slots.index(box)
            centre, R, wall_top = placement_target(task, p, dims[int(p["item"])])
            level = levels.get((p["face"], int(surfaces[int(p["item"])][p["face"]])), 0)
            m = executor.execute(
                box,
                int(p["item"]),
                p["face"],
                PlaceTarget(centre, R, wall_top),
                start_level=level,
            )
            actions.append(m)
            if m.status.startswith("failed"):
                # keep the cell consistent for the next actions: the unplaced box leaves the
                # cell (it stays in the record, with its reason and last offset)
                task.park_box(physics, box)
                m.status += " (box removed from the cell)"
            task.advance(physics, slot)
            # the belt brings the next box up to its stop (not part of any action's time,
            # as in the paper); this also refreshes the poses of teleported boxes
            executor.mover.hold(BELT_WAIT_S)
            print(
                f"item {p['item']:3d} {p['face']:5s} -> {m.status}: total {m.total_s:.2f} s, "
                f"transport {m.transport_s:.2f} s, reorient {m.reorient_s:.2f} s, "
                f"retries {m.retries}, settle {m.settle_mm:.1f} mm, tilt {m.tilt_deg:.1f} deg"
            )
    finally:
        if video is not None:
            video.close()
    planning = rec["cost_model"]
    rec["cost_model"] = {"name": "measured", "units": "s", "planning": planning}
    for p, m in zip(rec["placements"], actions, strict=True):
        p["time_cost"] = round(float(m.total_s), 4)
    rec["total_time"] = float(sum(p["time_cost"] for p in rec["placements"]))
    rec["sim"] = {
        "task": task_name,
        "cell_m": float(task.bin.cell_m),
        "actions": [m.to_record() for m in actions],
        # released boxes that tipped or came to rest off their planned pose
        "fallen": sum(1 for m in actions if m.status.startswith("placed:")),
        "tipped": sum(1 for m in actions if "tipped" in m.status),
        # never released in the bin (reason in the action's status)
        "failed": sum(1 for m in actions if m.status.startswith("failed")),
        "wall_s": round(time.time() - t_wall, 2),
        "sim_s": round(float(physics.data.time), 2),
    }
    out = Path(args.out)
    stem = f"{rec['policy']}-{task_name}-s{args.seed}-sim"
    write_record(out / f"{stem}.json", rec)
    metrics = physics_metrics(rec)
    (out / f"{stem}-metrics.json").write_text(json.dumps(metrics, indent=2) + "\n")
    print(json.dumps(metrics, indent=2))
    print(f"wrote {out / (stem + '.json')}" + (f" and {args.video}" if video is not None else ""))
    return 0


def truncate_record(rec: dict, n: int) -> dict:
    """The record of the first n placements (items kept up to the last one needed)."""
    if n < 1:
        raise ConfigError(f"max_items must be >= 1, got {n}")
    from step_sim.packing import BinState

    rec = dict(rec)
    rec["placements"] = rec["placements"][:n]
    if "items" in rec:  # a k-buffer that placed n items has seen at most k + n of them
        rec["items"] = rec["items"][: int(rec.get("buffer_size", 0)) + len(rec["placements"])]
    b = BinState(tuple(rec["bin_size"]))
    for p in rec["placements"]:
        b.place(tuple(p["size"]), tuple(p["position"]))
    rec["utilization"] = b.utilization
    rec["total_time"] = float(sum(p["time_cost"] for p in rec["placements"]))
    return rec


def physics_metrics(rec: dict) -> dict:
    """Summary of a physics episode record."""
    acts = rec["sim"]["actions"]
    tot = np.array([a["total_s"] for a in acts], float)
    released = [a for a in acts if a["status"].startswith("placed")]
    return {
        "policy": rec["policy"],
        "task": rec["sim"]["task"],
        "items_placed": sum(1 for a in acts if a["status"].startswith("placed")),
        "items": len(acts),
        "utilization_pct": round(100 * float(rec["utilization"]), 2),
        "total_time_s": round(float(tot.sum()), 2),
        "time_per_item_s": round(float(tot.mean()), 2) if len(tot) else 0.0,
        "retries": int(sum(a["retries"] for a in acts)),
        "fallen": rec["sim"]["fallen"],
        "tipped": rec["sim"]["tipped"],
        "failed": rec["sim"]["failed"],
        "placed_on_target": sum(1 for a in acts if a["status"] == "placed"),
        "max_settle_mm": round(max((a["settle_mm"] for a in released), default=0.0), 1),
        "max_tilt_deg": round(max((a["tilt_deg"] for a in released), default=0.0), 1),
        "mean_settle_mm": round(float(np.mean([a["settle_mm"] for a in released])), 1)
        if released
        else 0.0,
        "faces": {
            f: sum(1 for p in rec["placements"] if p["face"] == f)
            for f in ("top", "front", "back", "left", "right")
        },
        "wall_s": rec["sim"]["wall_s"],
        "sim_s": rec["sim"]["sim_s"],
    }


class _Video:
    # software EGL renders ~0.4 s per 480x360 frame on these CPUs: 10 fps keeps an
    # episode's video at ~4 s of rendering per simulated second
    def __init__(self, path: Path, cell, physics, fps: int = 10, size=(480, 360)):
        from step_sim.sim.render import VideoWriter, render_frame

        self._render, self._physics = render_frame, physics
        self.writer = VideoWriter(str(path), fps)
        self.every = max(1, int(round(1.0 / (fps * cell.control_dt))))
        self.size, self.k = size, 0
        cell.on_step = self.step

    def step(self) -> None:
        self.k += 1
        if self.k % self.every == 0:
            w, h = self.size
            self.writer.add(self._render(self._physics, camera="overview", width=w, height=h))

    def close(self) -> None:
        self.writer.close()


def _video(args, cell, physics) -> _Video | None:
    if getattr(args, "video", None) is None:
        return None
    path = Path(args.video)
    path.parent.mkdir(parents=True, exist_ok=True)
    return _Video(path, cell, physics)

"""The join of the grid packing core and the physics cell.

Grid <-> physical pose: a grid placement (position = front-left-bottom cell, size =
placed size in cells, face, rotated) maps to the bin frame through the cell's own
``bin.placement_center`` and to an orientation with the grasped face on top
(:func:`step_sim.control.executor.target_rotation`).

:func:`run_physics_episode` plays one episode in closed loop: the packing policy chooses
one item-face action on the grid env, the arm executes it in MuJoCo, and the grid then
holds what physics did before the policy chooses the next one (the grid plans with the
tool-aware variant of the policy's placement unless ``--placement`` names one:
:data:`TOOL_AWARE`):

* a box that settled on its planned pose (within the executor's ``fallen_mm`` /
  ``tipped_deg`` tolerances) stays as planned;
* a box that came to rest elsewhere inside the bin is withdrawn from the grid
  (``PackingEnv.withdraw_last``) and its world bounding box, voxelized outward, becomes an
  obstacle (:func:`obstacle_cells`; a tilted box blocks its columns up to the bin top:
  nothing is stacked on a slanted face);
* a box that ended outside the bin (never picked, dropped off the bin, left on the belt)
  is withdrawn without an obstacle, reported with its reason, and leaves the cell.

No box leaves the accounting: every action is a placement or a ``"removed"`` entry of the
record, and every action has its ``"sim"`` entry. The item stream is the env's seeded one;
MuJoCo cannot add bodies at run time, so the cell is built for the stream's first
``k + n`` items, n = the open-loop grid episode's length plus ``SPARE_ITEMS`` (or
``--max-items``); an episode that would need more stops there (``sim.stopped``). The record
is the env's record (schema step-sim.episode/1, with ``"removed"``) whose ``time_cost`` are
the measured ``total_s`` (cost model "measured"), plus ``"sim"`` extras (DESIGN.md).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError, SimulationError
from step_sim.physics_report import episode_video, physics_metrics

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


START_RULES = ("fastest-mean", "no-fail")


def start_levels(cost_model: str | None, rule: str = "fastest-mean") -> dict[tuple[str, int], int]:
    """(face, surface category) -> the speed level to start an action at.

    ``rule`` "fastest-mean": the level a calibrated table states as fastest on average
    once retries are counted (``speed_level``). "no-fail": the fastest measured level
    whose first attempts never failed in calibration (else the one failing least), for
    closed-loop episodes, where a box torn off in the air rarely comes back (the re-pick
    from where it fell fails) and costs more than the table's retry accounting says.
    With the assigned cost model there is no measurement, so every action starts at the
    fastest level (0) and retries walk down the ladder.
    """
    if rule not in START_RULES:
        from step_sim.errors import unknown_name

        raise unknown_name("start-level rule", rule, START_RULES)
    if cost_model in (None, "assigned"):
        return {}
    from step_sim.commands._packing_args import cost_model_spec
    from step_sim.packing import FACES, make_cost_model

    table = make_cost_model(cost_model_spec(cost_model))
    levels = {}
    for face in FACES:
        for cat in range(3):
            cell = table.data["faces"][face][str(cat)]
            level = cell.get("speed_level")
            per = cell.get("levels") or {}
            if rule == "no-fail" and per:
                level = min(per, key=lambda lv: (per[lv].get("fail_rate", 1.0), int(lv)))
            if level is not None:
                levels[(face, cat)] = int(float(level))
    return levels


START_RULE = "fastest-mean"
"""The start-level rule of physics episodes (see :func:`start_levels`)."""


TOOL_AWARE = True
"""Physics episodes plan with the tool-aware variant of the placement a policy would use
(``heuristic`` -> ``heuristic-tool``, ``contact`` -> ``contact-tool``,
step_sim/packing/placement_tool.py: no position where the gripper plate, lowered onto the
item's top face, meets a taller neighbour or a wall); ``--placement`` overrides."""


def _grid_args(args: argparse.Namespace, buffer_size: int) -> argparse.Namespace:
    grid_args = argparse.Namespace(**vars(args))
    grid_args.buffer = buffer_size
    for key, default in (
        ("simulations", None),
        ("variable_share", None),
        ("checkpoint", None),
        ("placement", None),
    ):
        if not hasattr(grid_args, key):
            setattr(grid_args, key, default)
    if TOOL_AWARE and grid_args.placement is None:
        grid_args.placement = physics_placement(grid_args)
    return grid_args


def physics_placement(args: argparse.Namespace) -> str | None:
    """The tool-aware variant of the placement ``build(args)`` would give the env, or None
    (keep it) for a module without one (learned placements, a policy's own module)."""
    from step_sim.commands._packing_args import build

    name = build(args)[0].placement.name
    return f"{name}-tool" if name in ("heuristic", "contact") else None


def grid_episode(args: argparse.Namespace, buffer_size: int) -> dict:
    """Play the grid episode with the chosen policy (open loop); returns its record."""
    from step_sim.commands._packing_args import build, episode_seeds, run_episode

    env, policy = build(_grid_args(args, buffer_size))
    ((env_seed, rng),) = episode_seeds(args.seed, 1)
    return run_episode(env, policy, env_seed, rng, args.preference)


SPARE_ITEMS = 24
"""Boxes built into the cell beyond the open-loop episode's length: withdrawn boxes free
grid space, so a closed-loop episode may consume more of the stream."""
AABB_TOL_M = 0.002
"""Slack when voxelizing a box's bounding box (m): a face within it of a cell boundary
does not claim the next cell (the boxes' own clearance is 4 mm)."""


def obstacle_cells(
    bin_, grid_size, p, R, half_extents, tilted: bool
) -> tuple[tuple[int, int, int], tuple[int, int, int]] | None:
    """Grid block (lo, hi) covering a box at world pose (p, R), voxelized outward and clipped
    to the grid; a ``tilted`` box blocks up to the grid top. None if it misses the grid."""
    half = np.abs(np.asarray(R).reshape(3, 3)) @ np.asarray(half_extents, float)
    rel_lo = (np.asarray(p) - half - bin_.origin) / bin_.cell_m
    rel_hi = (np.asarray(p) + half - bin_.origin) / bin_.cell_m
    tol = AABB_TOL_M / bin_.cell_m
    size = np.asarray(grid_size, int)
    lo = np.clip(np.floor(rel_lo + tol).astype(int), 0, size)
    hi = np.clip(np.ceil(rel_hi - tol).astype(int), 0, size)
    lo[2] = min(lo[2], size[2] - 1)  # resting on a stack that reaches the rim
    if tilted:
        hi[2] = size[2]
    if np.any(hi <= lo):
        return None
    return tuple(int(v) for v in lo), tuple(int(v) for v in hi)


def in_bin(bin_, p) -> bool:
    """Whether a box centre lies inside the bin's walls, below their top."""
    rel = np.asarray(p) - bin_.origin
    return bool(np.all(rel >= 0) and np.all(rel <= bin_.inner))


def run_physics_episode(args: argparse.Namespace) -> int:
    """`step-sim episode --sim`: each grid decision executed and timed in the MuJoCo cell,
    and the grid updated with what physics did before the next decision (closed loop)."""
    from step_sim import sim
    from step_sim.commands._packing_args import build, episode_seeds
    from step_sim.control.executor import Executor, PlaceTarget
    from step_sim.control.outcome import Outcome
    from step_sim.control.physics_cell import task_cell
    from step_sim.packing import write_record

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
    if max_items is not None and int(max_items) < 1:
        raise ConfigError(f"max_items must be >= 1, got {max_items}")
    t_wall = time.time()
    if max_items is None:
        n_actions = len(grid_episode(args, k)["placements"]) + SPARE_ITEMS
    else:
        n_actions = int(max_items)
    env, policy = build(_grid_args(args, k))
    ((env_seed, rng),) = episode_seeds(args.seed, 1)
    obs, _ = env.reset(seed=env_seed)
    policy.reset(rng)
    w = np.asarray(args.preference, dtype=float)
    stream = env.sampler.copy()
    items = list(env.buffer) + [stream.next() for _ in range(n_actions)]
    cell_env = sim.load(task_name, args.seed, items=items)
    cell_env.reset()
    task, physics = cell_env.task, cell_env.physics
    cell = task_cell(cell_env)
    video = episode_video(args, cell, physics)
    executor = Executor(cell)
    index = {int(b.spec.item_id): i for i, b in enumerate(task.boxes)}
    levels = start_levels(getattr(args, "cost_model", None), START_RULE)
    grid_size = env.bin.size
    actions, measured, stopped = [], {}, None
    faces: dict[str, int] = {}
    done = not bool(obs["action_mask"].any())
    try:
        while not done:
            if len(actions) >= n_actions:
                stopped = f"the cell holds {len(items)} boxes ({n_actions} actions)"
                break
            before = env.bin.copy()
            obs, _, term, trunc, info = env.step(policy.act(env, obs, w))
            done = term or trunc
            pl = info["placement"]
            item = next(it for it in items if it.id == pl.item)
            box = index[int(pl.item)]
            if box not in task.slots:
                raise SimulationError(f"item {pl.item} is not on the conveyor (slots {task.slots})")
            slot = task.slots.index(box)
            p = pl.to_json()
            centre, R, wall_top = placement_target(task, p, item.dims)
            level = levels.get((pl.face, int(item.surfaces[pl.face])), 0)
            m = executor.execute(
                box, int(pl.item), pl.face, PlaceTarget(centre, R, wall_top), start_level=level
            )
            actions.append(m)
            faces[pl.face] = faces.get(pl.face, 0) + 1
            measured[int(pl.item)] = float(m.total_s)
            if m.status != "placed":
                p_box, R_box = cell.box_pose(box)
                block = None
                if in_bin(task.bin, p_box):
                    tilted = m.tilt_deg > executor.cfg.tipped_deg
                    block = obstacle_cells(
                        task.bin, grid_size, p_box, R_box, cell.box_half_extents(box), tilted
                    )
                    m.note(
                        f"(in the bin: obstacle {block[0]}..{block[1]})"
                        if block
                        else "(in the bin, outside the grid)"
                    )
                else:
                    # out of the bin (belt, floor, rim): the box leaves the cell
                    task.park_box(physics, box)
                    m.outcome = Outcome.OUTSIDE
                    m.note("(outside the bin: removed from the cell)")
                obs, term = env.withdraw_last(
                    before, block, time_cost=round(float(m.total_s), 4), reason=m.status
                )
                done = term or trunc
            task.advance(physics, slot)
            # the belt brings the next box up to its stop (not part of any action's time,
            # as in the paper); this also refreshes the poses of teleported boxes
            executor.mover.hold(BELT_WAIT_S)
            print(
                f"item {pl.item:3d} {pl.face:5s} -> {m.status}: total {m.total_s:.2f} s, "
                f"transport {m.transport_s:.2f} s, reorient {m.reorient_s:.2f} s, "
                f"retries {m.retries}, settle {m.settle_mm:.1f} mm, tilt {m.tilt_deg:.1f} deg"
            )
    finally:
        if video is not None:
            video.close()
    rec = env.record(getattr(policy, "name", str(policy)), w)
    planning = rec["cost_model"]
    rec["cost_model"] = {"name": "measured", "units": "s", "planning": planning}
    for p in rec["placements"]:
        p["time_cost"] = round(measured[int(p["item"])], 4)
    rec["total_time"] = float(
        sum(p["time_cost"] for p in rec["placements"])
        + sum(r["time_cost"] for r in rec.get("removed", []))
    )
    rec["seed_root"] = args.seed
    # placed boxes that a later action knocked off their pose (the grid still has them)
    disturbed = []
    for p in rec["placements"]:
        b = index[int(p["item"])]
        centre, R, _ = placement_target(
            task, p, next(it.dims for it in items if it.id == p["item"])
        )
        if np.linalg.norm(cell.box_pose(b)[0] - centre) * 1000 > executor.cfg.fallen_mm:
            disturbed.append(int(p["item"]))
    removed = rec.get("removed", [])
    rec["sim"] = {
        "task": task_name,
        "cell_m": float(task.bin.cell_m),
        "closed_loop": True,
        "actions": [m.to_record() for m in actions],
        # released boxes that tipped or came to rest off their planned pose
        "fallen": sum(1 for m in actions if m.status.startswith("placed:")),
        "tipped": sum(1 for m in actions if "tipped" in m.status),
        # never released in the bin (reason in the action's status)
        "failed": sum(1 for m in actions if m.status.startswith("failed")),
        "obstacles": sum(1 for r in removed if r["block"] is not None),
        "outside_bin": sum(1 for r in removed if r["block"] is None),
        "disturbed": disturbed,
        "faces": faces,
        "stopped": stopped,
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

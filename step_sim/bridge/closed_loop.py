"""One physics episode in closed loop: the grid decides, the arm executes, the grid then
holds what physics did before the next decision.

* a box that settled on its planned pose (``Outcome.PLACED``: within the executor's
  ``fallen_mm`` / ``tipped_deg``) stays as planned;
* a box that came to rest elsewhere inside the bin is withdrawn from the grid
  (``PackingEnv.withdraw_last``) and its world bounding box, voxelized outward, becomes an
  obstacle (:func:`~step_sim.bridge.pose.obstacle_cells`; a tilted box blocks its columns
  up to the bin top: nothing is stacked on a slanted face);
* a box that ended outside the bin (never picked, dropped off the bin, left on the belt)
  is withdrawn without an obstacle, its outcome becomes ``Outcome.OUTSIDE`` (the join sees
  the bin, the executor does not), and it leaves the cell;
* a box placed earlier that physics moved since (knocked by a later action, or settled
  tilted) stays placed in the grid and also becomes an obstacle where it really lies
  (:func:`~step_sim.bridge.cell_checks.moved_blocks`, ``PackingEnv.obstruct``); one
  pushed out of the bin is listed in ``sim.moved_outside``.

No box leaves the accounting: every action is a placement or a ``"removed"`` entry of the
record and has its ``"sim"`` action entry. The record is the env's (schema
step-sim.episode/1, with ``"removed"``) whose ``time_cost`` are the measured ``total_s``
(cost model "measured"), plus the ``"sim"`` extras (docs/design.md). This module neither
prints nor writes files: :func:`run_closed_loop` returns a :class:`PhysicsEpisode`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from step_sim.bridge.cell_checks import (
    OnBelt,
    blockers,
    count_outcomes,
    disturbed,
    left_on_belt,
    moved_blocks,
)
from step_sim.bridge.pose import in_bin, obstacle_cells, placement_target, slide_direction
from step_sim.bridge.setup import CELL_ITEMS, box_specs, episode_items, start_levels
from step_sim.bridge.video import VIDEO_STYLE, VideoStyle
from step_sim.control.cell_paths import FAST, CellPaths
from step_sim.episodes import Episode
from step_sim.errors import ConfigError, SimulationError
from step_sim.packing.faces import N_FACES
from step_sim.packing.support import support_case

BELT_WAIT_S = 1.5
"""Seconds the arm waits after a pick for the belt (runs 1 s after a feed) to settle."""
REPLAN = True
"""An item-face the executor could not plan before the box moved is masked in the grid
(``PackingEnv.forbid``) and the policy decides again; False: the action is reported
failed and the box leaves the cell (the behaviour before; kept for comparisons)."""
WALL_CLOCK_KEYS = ("wall_s", "render")
"""Keys of ``record["sim"]`` that depend on the machine, not on the seed."""


@dataclass
class PhysicsEpisode:
    """What one closed-loop episode produced."""

    record: dict
    """The episode record (validates with ``step-sim validate``)."""
    video: dict | None = None
    """Video stats (path, frames, size, render_s) when one was rendered."""
    timings: dict = field(default_factory=dict)
    """Wall seconds: ``build`` (env, policy, cell) and ``loop`` (decisions + physics)."""
    cell_env: object = None
    """The cell's composer environment at the end (``.physics`` to render it; it owns
    the physics, which lives as long as this does; not picklable)."""


def run_closed_loop(
    episode: Episode,
    on_action: Callable[[dict], None] | None = None,
    paths: CellPaths = FAST,
    video_style: VideoStyle = VIDEO_STYLE,
) -> PhysicsEpisode:
    """Play ``episode`` (a physics :class:`~step_sim.episodes.EpisodeSpec`, built) in the
    MuJoCo cell. ``on_action`` sees each action's record entry as it ends (progress).
    ``paths`` and ``video_style`` choose implementations, not outcomes: the legacy ones
    (``control.cell_paths.LEGACY``, ``bridge.video.LEGACY_STYLE``) play the same episode
    slower (``step-sim bench physics`` runs both)."""
    from step_sim import sim
    from step_sim.bridge.video import EpisodeVideo
    from step_sim.control.executor import Executor, PlaceTarget
    from step_sim.control.outcome import Outcome
    from step_sim.control.physics_cell import task_cell

    spec, env = episode.spec, episode.env
    if spec.task is None:
        raise SimulationError(f"episode spec of {spec.policy} has no physics task")
    t0 = time.perf_counter()
    obs = episode.reset()
    n_actions = CELL_ITEMS if spec.max_items is None else int(spec.max_items)
    items = episode_items(env, n_actions)
    by_id = {it.id: it for it in items}
    cell_env = sim.load(spec.task, episode.physics_seed, specs=box_specs(items))
    cell_env.reset()
    task, physics = cell_env.task, cell_env.physics
    if tuple(env.config.bin_size) != tuple(task.bin.grid):
        raise ConfigError(
            f"packing bin {tuple(env.config.bin_size)} is not the cell's grid "
            f"{tuple(task.bin.grid)} (CellLayout.grid)"
        )
    cell = task_cell(cell_env, paths=paths)
    video = (
        EpisodeVideo(spec.video, cell, physics, style=video_style)
        if spec.video is not None
        else None
    )
    executor = Executor(cell)
    index = {int(b.spec.item_id): i for i, b in enumerate(task.boxes)}
    levels = start_levels(spec.cost_model.text(), spec.start_rule)
    t_loop = time.perf_counter()
    entries: list[dict] = []
    rejected: list[dict] = []
    diverted: list[int] = []
    pending_s = 0.0
    measured: dict[int, float] = {}
    faces: dict[str, int] = {}
    stopped = None
    moved: dict[int, tuple | None] = {}  # item -> the obstacle block its real pose claims
    done = not bool(obs["action_mask"].any())
    try:
        while not done:
            if len(entries) + len(diverted) >= n_actions:
                stopped = f"the cell holds {len(items)} boxes ({n_actions} actions)"
                break
            before = env.bin.copy()
            snap = env.snapshot()
            action = episode.policy.act(env, obs, episode.preference)
            planned_s = env.time_cost(action)
            obs, _, term, trunc, info = env.step(action)
            done = term or trunc
            pl = info["placement"]
            # the grid's support rule for this placement, on the heightmap it was made on
            support = support_case(before.heightmap, pl.size, pl.position)
            item = by_id[int(pl.item)]
            box = index[int(pl.item)]
            if box not in task.slots:
                raise SimulationError(f"item {pl.item} is not on the conveyor (slots {task.slots})")
            slot = task.slots.index(box)
            if slot != action // N_FACES:  # the table's slot term prices buffer positions
                raise SimulationError(
                    f"item {pl.item} stands in belt slot {slot} but buffer position "
                    f"{action // N_FACES}: the grid's buffer and the belt disagree"
                )
            start_pose = cell.box_pose(box)
            centre, R, wall_top = placement_target(task, pl.to_json(), item.dims)
            slide = slide_direction(
                before.heightmap, pl.position, pl.size, task.bin.layout.wall_gaps
            )
            target = PlaceTarget(centre, R, wall_top, slide)
            surface = int(item.surfaces[pl.face])
            level = levels.get((pl.face, surface), 0)
            if video is not None:
                video.start_action(int(pl.item), pl.face, level)
            m = executor.execute(box, int(pl.item), pl.face, target, start_level=level)
            belt = left_on_belt(m, start_pose, cell.box_pose(box), task, slot)
            if REPLAN and belt is not OnBelt.NO:
                # the cell cannot do this item-face where the box stands: the grid
                # decides again without it (the box stays on the belt, nothing is lost);
                # a box that tipped on the belt goes down the reject lane
                env.restore(snap)
                if belt is OnBelt.UPRIGHT:
                    obs, done = env.forbid(int(pl.item), pl.face)
                pending_s += float(m.total_s)
                refusal = {"item": int(pl.item), "face": pl.face, "outcome": m.outcome.value,
                           "reason": m.reason, "sim_s": round(float(m.total_s), 4)}  # fmt: skip
                if executor.blocked:
                    refusal["blockers"] = blockers(cell, box, env.placements, task, by_id, index)
                rejected.append(refusal)
                if belt is OnBelt.TIPPED or all(
                    (int(pl.item), f) in env.forbidden for f in env.config.faces
                ):
                    # no face works: the box goes down the reject lane, the belt moves up
                    task.park_box(physics, box)
                    task.advance(physics, slot)
                    executor.mover.hold(BELT_WAIT_S)
                    why = (
                        "tipped on the belt" if belt is OnBelt.TIPPED else "no face the cell can do"
                    )
                    obs, done = env.divert(int(pl.item), f"diverted: {why}")
                    diverted.append(int(pl.item))
                continue
            m.total_s += pending_s  # time the arm spent on rejected plans before this one
            pending_s = 0.0
            faces[pl.face] = faces.get(pl.face, 0) + 1
            measured[int(pl.item)] = float(m.total_s)
            if m.outcome is not Outcome.PLACED:
                p_box, R_box = cell.box_pose(box)
                block = None
                if in_bin(task.bin, p_box):
                    tilted = m.tilt_deg > executor.cfg.tipped_deg
                    he = cell.box_half_extents(box)
                    block = obstacle_cells(task.bin, env.bin.size, p_box, R_box, he, tilted)
                    m.note(
                        f"(in the bin: obstacle {block[0]}..{block[1]})"
                        if block
                        else "(in the bin, outside the grid)"
                    )
                else:  # out of the bin (belt, floor, rim): the box leaves the cell
                    task.park_box(physics, box)
                    m.outcome = Outcome.OUTSIDE
                    m.note("(outside the bin: removed from the cell)")
                obs, term = env.withdraw_last(
                    before, block, time_cost=round(float(m.total_s), 4), reason=m.status
                )
                done = term or trunc
            p_end = cell.box_pose(box)[0]
            entry = m.to_record() | {
                "settle_xy_mm": round(float(np.linalg.norm(p_end[:2] - centre[:2]) * 1000), 2),
                "face": pl.face,
                "surface": surface,
                "mass_kg": round(float(task.boxes[box].spec.mass), 4),
                "start_level": int(level),
                "planned_s": round(float(planned_s), 4),
                "support": support.value,
                "cell": [int(v) for v in pl.position],
                "slot": int(slot),
            }
            entries.append(entry)
            if video is not None:
                video.end_action(int(pl.item), pl.face, m.level, m.total_s, m.outcome)
            if on_action is not None:
                on_action(entry)
            task.advance(physics, slot)
            # the belt brings the next box up to its stop (not part of any action's time,
            # as in the paper); this also refreshes the poses of teleported boxes
            executor.mover.hold(BELT_WAIT_S)
            # placed boxes physics moved (knocked, settled tilted) become obstacles where
            # they really lie; otherwise the next plans aim at the space they took (seen:
            # one such box made every later target "blocked" and 62 boxes were diverted)
            for moved_item, block in moved_blocks(
                env.placements, task, cell, by_id, index, env.bin.size
            ):
                if moved.get(moved_item, ()) == block:
                    continue
                moved[moved_item] = block
                if block is not None:
                    obs, done = env.obstruct(block, moved_item, "moved after its placement")
    finally:
        if video is not None:
            video.close()
    if pending_s and entries:
        # refusals after the last action (then a diversion, or the end): their arm time
        # goes to the last action, as a refusal's goes to the next one
        last = entries[-1]
        last["total_s"] = round(last["total_s"] + pending_s, 4)
        measured[int(last["item"])] += pending_s
        pending_s = 0.0
    rec = env.record(episode.policy_name, episode.preference)
    rec["cost_model"] = {"name": "measured", "units": "s", "planning": rec["cost_model"]}
    for p in rec["placements"]:
        p["time_cost"] = round(measured[int(p["item"])], 4)
    removed = rec.get("removed", [])
    for r in removed:
        if int(r["item"]) in measured:
            r["time_cost"] = round(measured[int(r["item"])], 4)
    rec["total_time"] = float(
        sum(p["time_cost"] for p in rec["placements"]) + sum(r["time_cost"] for r in removed)
    )
    rec["seed_root"] = spec.seed
    knocked_off = disturbed(env.placements, task, cell, by_id, index, executor.cfg)
    t_end = time.perf_counter()
    lane = set(diverted) | set(env.filtered)  # the reject lane, not lost boxes
    rec["sim"] = {
        "task": spec.task,
        "cell_m": float(task.bin.cell_m),
        "closed_loop": True,
        "episode": spec.index,
        "physics_seed": episode.physics_seed,
        "actions": entries,
        "rejected": rejected,
        "diverted": diverted,
        "filtered": env.filtered,
        "rejected_s": round(sum(r["sim_s"] for r in rejected), 4),
        "unassigned_s": round(pending_s, 4),
        "outcomes": count_outcomes(entries),
        "obstacles": sum(1 for r in removed if r["block"] is not None),
        "outside_bin": sum(1 for r in removed if r["block"] is None and r["item"] not in lane),
        "disturbed": knocked_off,
        "moved_outside": sorted(i for i, b in moved.items() if b is None),
        "faces": faces,
        "stopped": stopped,
        "sim_s": round(float(physics.data.time), 2),
        "wall_s": round(t_end - t0, 2),
    }
    stats = video.stats() if video is not None else None
    if stats is not None:
        rec["sim"]["render"] = stats
    timings = {"build": t_loop - t0, "loop": t_end - t_loop}
    return PhysicsEpisode(rec, stats, timings, cell_env)

"""What the join checks in the cell around an action: whether a failed action left the box
on its conveyor slot or the staging table (so the grid may decide again, or it is
diverted if it tipped), which placed boxes a later action knocked off their cells, where
placed boxes really lie when physics moved them (the grid then holds them as obstacles
there), which placed boxes a blocked target met, and the outcome counts.
"""

from __future__ import annotations

from enum import Enum

import numpy as np

from step_sim.bridge.pose import placement_target

STILL_DEG = 5.0
"""Box tilt (deg) below which a box left on its slot counts as upright."""
SLANT_DEG = 5.0
"""Tilt (deg) of a placed box above which nothing is stacked on it: its columns become an
obstacle up to the grid top (a slanted top tips what lands on it). A box settled 12 deg
tilted still counts as on target (``ExecutorConfig.tipped_deg`` 15 deg) but rises into its
neighbours' cells: while the grid held such a box flat, every later target beside it was
"blocked" (24 boxes of one episode diverted)."""
MOVED_TOL_M = 0.010
"""A placed box claims a neighbouring grid cell only where it reaches more than this into
it (m): up to that the executor nudges the next box's target clear
(``control.pick_plan.NUDGE_M``, 10 mm)."""


def _pose_error(task, cell, p, by_id, index) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(world position error (m), planned rotation, actual rotation) of placement ``p``'s
    box against the pose its grid placement planned."""
    centre, R, _ = placement_target(task, p.to_json(), by_id[int(p.item)].dims)
    pos, R_now = cell.box_pose(index[int(p.item)])
    return np.asarray(pos) - centre, R, R_now


def disturbed(placements, task, cell, by_id, index, cfg) -> list[int]:
    """Items placed on target that a later action knocked more than ``cfg.fallen_mm`` off
    their planned pose (the grid still has them where they were placed)."""
    out = []
    for p in placements:
        err, _, _ = _pose_error(task, cell, p, by_id, index)
        if np.linalg.norm(err) * 1000 > cfg.fallen_mm:
            out.append(int(p.item))
    return out


def moved_blocks(placements, task, cell, by_id, index, grid_size) -> list[tuple[int, tuple | None]]:
    """(item, block) for each placed box whose real pose claims grid cells beyond its
    planned block (:func:`~step_sim.bridge.pose.obstacle_cells` with ``MOVED_TOL_M``;
    tilted past ``SLANT_DEG``: to the grid top); block None: the box lies outside the bin."""
    from step_sim.bridge.pose import in_bin, obstacle_cells
    from step_sim.control.measure import tilt_angle

    out = []
    for p in placements:
        box = index[int(p.item)]
        _, R, R_now = _pose_error(task, cell, p, by_id, index)
        pos = cell.box_pose(box)[0]
        if not in_bin(task.bin, pos):
            out.append((int(p.item), None))
            continue
        tilted = tilt_angle(R, R_now) > SLANT_DEG
        he = cell.box_half_extents(box)
        real = obstacle_cells(task.bin, grid_size, pos, R_now, he, tilted, MOVED_TOL_M)
        lo, hi = np.asarray(p.position), np.asarray(p.position) + np.asarray(p.size)
        if real is not None and (
            np.any(np.asarray(real[0]) < lo) or np.any(np.asarray(real[1]) > hi)
        ):
            out.append((int(p.item), real))
    return out


def blockers(cell, box: int, placements, task, by_id, index) -> list[dict]:
    """The placed boxes a blocked target met (the cell's
    ``collision.last_collision_boxes``), each with how far it sits from its planned pose
    (horizontal mm) and its tilt (deg)."""
    from step_sim.control.measure import tilt_angle

    by_box = {index[int(p.item)]: p for p in placements}
    out = []
    for b in cell.collision.last_collision_boxes:
        if b == box or b not in by_box:
            continue
        err, R, R_now = _pose_error(task, cell, by_box[b], by_id, index)
        out.append(
            {"item": int(by_box[b].item),
             "offset_xy_mm": round(float(np.linalg.norm(err[:2]) * 1000), 1),
             "tilt_deg": round(float(tilt_angle(R, R_now)), 1)}
        )  # fmt: skip
    return out


class OnBelt(Enum):
    """Where a box whose every attempt failed before it was carried to its target ended."""

    NO = "no"
    """Carried and lost, or off its slot and the staging table: the action stands."""
    UPRIGHT = "upright"
    """On its conveyor slot or the staging table, upright: the grid may decide again (the
    executor plans from the box's actual pose)."""
    TIPPED = "tipped"
    """On its slot or the table but tipped (its faces are not the grid's any more):
    diverted."""


def on_its_slot(task, slot: int, p) -> bool:
    """Whether a box centre ``p`` lies over conveyor slot ``slot``: on the belt across it,
    within half a slot pitch along it, and less than 0.5 m above the belt top."""
    centre, _ = task.conveyor.slot_pose(slot)
    lay = task.conveyor.layout
    rel = np.asarray(p, float) - centre
    return bool(
        abs(rel[0]) < lay.conveyor_width / 2
        and abs(rel[1]) < lay.slot_pitch / 2
        and 0 < rel[2] < 0.5
    )


def on_staging_table(task, p) -> bool:
    """Whether a box centre ``p`` lies over the staging table, less than 0.5 m above its
    top (a box the staging detour set down, then found too weak a grip on)."""
    top = np.asarray(task.staging_top_center, float)
    half = np.asarray(task.conveyor.layout.staging_size, float) / 2
    rel = np.asarray(p, float) - top
    return bool(np.all(np.abs(rel[:2]) < half) and 0 < rel[2] < 0.5)


def left_on_belt(m, start: tuple, end: tuple, task, slot: int) -> OnBelt:
    """Whether every attempt of ``m`` failed before the box was carried (a plan, a seal,
    a grip found too weak after the grasp) and the box is still on its slot or on the
    staging table (set down there by the detour), and how it stands. The vacuum pulls a
    box into the cups before the grip is checked and lets it go again; it drops back off
    its pose (seen: 40-100 mm, and tall boxes tipped), but it is still on the belt, not
    lost (before, a box more than 60 mm off its start was counted outside the bin)."""
    from step_sim.control.measure import tilt_angle

    if not m.outcome.planning or not all(a.planning for a in m.attempts):
        return OnBelt.NO
    if not (on_its_slot(task, slot, end[0]) or on_staging_table(task, end[0])):
        return OnBelt.NO
    return OnBelt.UPRIGHT if tilt_angle(start[1], end[1]) < STILL_DEG else OnBelt.TIPPED


def count_outcomes(entries: list[dict]) -> dict[str, int]:
    """Actions per outcome value, every outcome listed (zeros included)."""
    from step_sim.control.outcome import Outcome, parse_outcome

    counts = dict.fromkeys(Outcome, 0)
    for e in entries:
        counts[parse_outcome(e["outcome"])] += 1
    return {o.value: n for o, n in counts.items()}

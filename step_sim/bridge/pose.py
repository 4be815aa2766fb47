"""Grid <-> physical pose: where a grid placement puts a box, and which grid cells a box
that physics left elsewhere occupies.

A grid placement (position = front-left-bottom cell, size = placed size in cells, face,
rotated) maps to the bin frame through the cell's own ``bin.placement_center`` and to an
orientation with the grasped face on top (:func:`step_sim.control.paths.target_rotation`).
The way back (:func:`obstacle_cells`) voxelizes a box's world bounding box outward.
"""

from __future__ import annotations

import numpy as np

from step_sim.errors import SimulationError

AABB_TOL_M = 0.002
"""Slack when voxelizing a box's bounding box (m): a face within it of a cell boundary
does not claim the next cell (the boxes' own clearance is 4 mm)."""


def placement_target(task, placement: dict, dims) -> tuple[np.ndarray, np.ndarray, float]:
    """(box centre, box rotation, transit clearance z) in the world for a grid placement."""
    from step_sim.control.paths import target_rotation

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


EDGE_OPEN_M = 0.03
"""A grid edge at least this far (m) from its bin wall is open floor for
:func:`slide_direction`: above the 25 mm of creep in the cups measured over a carry."""


def slide_direction(
    heightmap, position, size, wall_gaps_m=(0.0, 0.0, 0.0, 0.0)
) -> tuple[float, float]:
    """Side (world x, y; -1, 0 or 1 each) from which a placement's box comes down
    (``PlaceTarget.slide``): along an axis with a wall or a column taller than the box's
    bottom on one side only, it comes in from the other side; 0 where both sides are open
    or both are blocked. ``heightmap`` is the grid's before the placement (cells);
    ``wall_gaps_m`` (x-, x+, y-, y+; ``CellLayout.wall_gaps``) say how far the bin walls
    stand off the grid's edges: an edge at least ``EDGE_OPEN_M`` from its wall is open.

    Offset along both axes, the box comes down over the corner cell diagonal to its
    footprint on the open sides; where that column is taller than the box's bottom (the
    two side lines are open, the corner is not), it comes in along one axis only: the one
    whose blocked side is higher (a wall highest; x on a tie). Measured: a 40 cm tall box
    offset 12 mm along both axes into such a corner pushed the stack there 70-100 mm and
    knocked 7 placed boxes off their cells (whole bin, round 7, top-face-space episode 7)."""
    hm = np.asarray(heightmap)
    pos, sz = [int(v) for v in position], [int(v) for v in size]
    out = []
    for axis in range(2):
        low = _side_blocked(hm, pos, sz, axis, pos[axis] - 1, wall_gaps_m[2 * axis])
        high = _side_blocked(hm, pos, sz, axis, pos[axis] + sz[axis], wall_gaps_m[2 * axis + 1])
        out.append(float(low) - float(high))
    if out[0] and out[1]:
        # the open side's line (the box comes down over it) and the blocked one it ends at
        open_col = [pos[a] + sz[a] if out[a] > 0 else pos[a] - 1 for a in range(2)]
        ends_at = [pos[a] - 1 if out[a] > 0 else pos[a] + sz[a] for a in range(2)]
        cx, cy = open_col
        if 0 <= cx < hm.shape[0] and 0 <= cy < hm.shape[1] and hm[cx, cy] > pos[2]:
            h = [_side_height(hm, pos, sz, a, ends_at[a]) for a in range(2)]
            out[1 if h[0] >= h[1] else 0] = 0.0
    return out[0], out[1]


def empty_heightmap(layout) -> np.ndarray:
    """The height map (cells) of the layout's empty bin: its kept-out blocks filled, as
    the grid env starts an episode (``BinState.block``)."""
    from step_sim.packing import BinState

    state = BinState(layout.grid)
    for lo, hi in layout.keep_out:
        state.block(lo, hi)
    return state.heightmap


def place_target(task, placement: dict, dims, heightmap):
    """The arm's target (``control.paths.PlaceTarget``) for a grid placement: the box pose
    of :func:`placement_target` and the side it comes down from, :func:`slide_direction`
    on ``heightmap``, the grid's before the placement (zeros: an empty bin)."""
    from step_sim.control.paths import PlaceTarget

    centre, R, wall_top = placement_target(task, placement, dims)
    gaps = task.bin.layout.wall_gaps
    slide = slide_direction(heightmap, placement["position"], placement["size"], gaps)
    return PlaceTarget(centre, R, wall_top, slide)


def _side_height(hm: np.ndarray, pos, sz, axis: int, col: int) -> float:
    """The tallest column (cells) of grid line ``col`` along ``axis`` beside a placement;
    inf beyond the grid (a wall)."""
    if col < 0 or col >= hm.shape[axis]:
        return float("inf")
    other = slice(pos[1 - axis], pos[1 - axis] + sz[1 - axis])
    return float((hm[col, other] if axis == 0 else hm[other, col]).max())


def _side_blocked(hm: np.ndarray, pos, sz, axis: int, col: int, wall_gap_m: float) -> bool:
    """Whether grid line ``col`` along ``axis`` beside a placement is a wall closer than
    ``EDGE_OPEN_M`` or holds a column taller than the placement's bottom."""
    if col < 0 or col >= hm.shape[axis]:
        return wall_gap_m < EDGE_OPEN_M
    return _side_height(hm, pos, sz, axis, col) > pos[2]


def obstacle_cells(
    bin_, grid_size, p, R, half_extents, tilted: bool, tol_m: float = AABB_TOL_M
) -> tuple[tuple[int, int, int], tuple[int, int, int]] | None:
    """Grid block (lo, hi) covering a box at world pose (p, R), voxelized outward (a face
    within ``tol_m`` of a cell boundary does not claim the next cell) and clipped to the
    grid; a ``tilted`` box blocks up to the grid top. None if it misses the grid."""
    half = np.abs(np.asarray(R).reshape(3, 3)) @ np.asarray(half_extents, float)
    rel_lo = (np.asarray(p) - half - bin_.grid_origin) / bin_.cell_m
    rel_hi = (np.asarray(p) + half - bin_.grid_origin) / bin_.cell_m
    tol = tol_m / bin_.cell_m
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

"""What the straight lift of a pick must clear before the box moves sideways, a part of
the pick planner (``PickPlanner.loaded_poses``): the tops of the boxes beside it on the
belt, of a box waiting on the staging table, and, for a pick from the table, the bin rim.
"""

from __future__ import annotations

import numpy as np

from step_sim.control.paths import PlaceTarget
from step_sim.errors import ConfigError

STAGING_REACH_M = 0.35
"""A box whose centre is this close (m, horizontally) to the staging table's centre is on
the table (its top is 0.5 x 0.5 m: the half diagonal)."""


def lift_clear_z(cell, cfg, box: int, p_b, dest: PlaceTarget) -> float | None:
    """World z the straight lift of ``box`` from ``p_b`` must clear (``cfg``: the
    executor's ``ExecutorConfig``): the belt neighbours' tops, the top of a box waiting on
    the staging table (the swing from the belt's downstream slot passes over the table: a
    stick picked there hit a 3 x 5 x 4 box left on the table and tore off), and for a
    pick from the table ``dest.clear_z`` (the bin rim): the table stands 0.4 m from the
    bin's near corner, inside the swing's climb (``paths.CLIMB_SHARE``), and a 1 x 5 x 3
    box picked there by its top scraped wall_left's top edge. None: nothing to clear."""
    tops = [neighbour_top(cell, box, p_b, cfg.neighbour_m)]
    try:
        centre = np.asarray(cell.staging_pose()[0], float)
    except (AttributeError, ConfigError):  # a cell without a staging table
        return tops[0]
    tops.append(neighbour_top(cell, box, centre, STAGING_REACH_M))
    if np.linalg.norm(np.asarray(p_b)[:2] - centre[:2]) <= STAGING_REACH_M:
        tops.append(dest.clear_z)
    tops = [t for t in tops if t is not None]
    return max(tops) if tops else None


def neighbour_top(cell, box: int, p_b, radius: float) -> float | None:
    """Highest top (world z) of the boxes other than ``box`` within ``radius`` of ``p_b``,
    horizontally; None when there are none."""
    top = None
    for other in range(len(getattr(cell, "boxes", ()))):
        if other == box:
            continue
        p, R = cell.box_pose(other)
        if np.linalg.norm(p[:2] - np.asarray(p_b)[:2]) > radius:
            continue
        z = float(p[2] + np.abs(R[2]) @ cell.box_half_extents(other))
        top = z if top is None else max(top, z)
    return top

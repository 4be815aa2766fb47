"""Reachability sweep of the cell layout with a downward tool (numpy IK, no MuJoCo).

For every bin grid cell (i, j, k) the target is the suction site at the centre of the
cell's top face (where the cups sit on a one-cell box placed there) pointing straight
down, with the tool yawed toward the base (any yaw is allowed for a box grasp, and this
one keeps the wrist away from its limits). For every conveyor slot the target is the top
centre of the smallest and the largest box. Solutions must converge within the datasheet
joint ranges. Neighbouring cells warm-start each other, so a full sweep takes seconds.
"""

from __future__ import annotations

import itertools

import numpy as np

from step_sim.sim import kinematics as kin
from step_sim.sim.gripper import tool_transform
from step_sim.sim.layout import CellLayout

SEEDS = (
    np.array([0.0, 0.3, 0.3, 0.0, 1.0, 0.0]),
    np.array([0.0, 0.8, -0.2, 0.0, 1.0, 0.0]),
    np.array([0.0, -0.3, 0.8, 0.0, 0.8, 0.0]),
)


def tool_down_target(p_base: np.ndarray, yaw: float) -> np.ndarray:
    """4x4 pose: site z = -z (down), site x = (cos yaw, sin yaw, 0), at p_base."""
    x = np.array([np.cos(yaw), np.sin(yaw), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    t = np.eye(4)
    t[:3, :3] = np.c_[x, np.cross(z, x), z]
    t[:3, 3] = p_base
    return t


def solve_down(p_world: np.ndarray, layout: CellLayout, q_start=None) -> tuple[np.ndarray, bool]:
    """IK for the suction site at a world point, tool down; tries warm start then seeds."""
    p = np.asarray(p_world, float) - [0.0, 0.0, layout.base_height]
    yaw = float(np.arctan2(p[1], p[0]))
    target = tool_down_target(p, yaw)
    starts = ([] if q_start is None else [q_start]) + [s.copy() for s in SEEDS]
    tool = tool_transform()
    q = starts[0]
    for s in starts:
        s = s.copy()
        if s is not q_start:
            s[0] = yaw
        q, ok = kin.solve_ik(target, s, tool, iters=150)
        if ok:
            return q, True
    return q, False


def bin_targets(layout: CellLayout) -> dict[tuple[int, int, int], np.ndarray]:
    origin, c = np.array(layout.grid_origin), layout.cell_m
    nx, ny, nz = layout.grid
    return {
        (i, j, k): origin + [(i + 0.5) * c, (j + 0.5) * c, (k + 1) * c]
        for k, j, i in itertools.product(range(nz), range(ny), range(nx))
    }


def sweep_bin(layout: CellLayout) -> tuple[list, dict]:
    """Unreachable bin cells and the joint solution of every cell."""
    fails, sols, prev = [], {}, None
    for key, p in bin_targets(layout).items():
        q, ok = solve_down(p, layout, prev)
        sols[key] = q
        prev = q if ok else None
        if not ok:
            fails.append(key)
    return fails, sols


def sweep_slots(layout: CellLayout, k: int, heights_m=(0.076, 0.396)) -> list:
    """Unreachable (slot, box height) pairs for top-down picks on the conveyor."""
    fails = []
    for slot, y in enumerate(layout.slot_y(k)):
        for h in heights_m:
            p = np.array([layout.conveyor_x, y, layout.conveyor_height + h])
            if not solve_down(p, layout)[1]:
                fails.append((slot, h))
    return fails

"""Collision-aware reach map of the cell: every bin cell and conveyor slot, tool down.

:mod:`step_sim.sim.reach` asks only whether IK converges; here every pose of a straight
tool-down descent from above the bin rim (where a carry arrives) to the cell is also
checked for contact between the arm or gripper and the cell (bin walls, belt, staging
table), on the built MuJoCo model (kinematics and collision detection only, no
stepping). A cell is reachable when the descent at one of two plate yaws (tool x toward
the base, or across) is clean down to it. At an edge cell the cups' target moves inward
just enough for the 210 x 130 mm plate to clear the walls (the grasp of a box whose top
covers that cell and is wide enough to take the plate: the tool-aware placement rule
keeps smaller boxes away from walls). One descent per bin column serves all its layers.

``step-sim reach-map --bin whole`` writes ``reach_map.json`` and ``reach_map.png``
into ``assets/reach/whole/`` (:func:`plot`: per column, the layers reachable at the better
yaw); ``--bin paper`` the paper grid's into ``assets/reach/paper/``.
"""

from __future__ import annotations

import itertools
from dataclasses import asdict, dataclass

import mujoco
import numpy as np

from step_sim.sim import kinematics as kin
from step_sim.sim.gripper import tool_transform
from step_sim.sim.layout import DEFAULT_LAYOUT, CellLayout
from step_sim.sim.reach import SEEDS, bin_targets, solve_down, tool_down_target

KNOWN_UNREACHABLE: tuple[str, ...] = ()
"""Cells a grid may choose that no clean tool-down descent reaches, in the layout of
every registered bin (``sim.layout.layout_for``): none. In the whole bin (11 x 14 x 10)
the two bottom layers of the 2 x 2 columns at each near corner are out of reach, the
forearm's wrist housing (link4) meeting the side wall: those 16 cells are its keep-out
(``step_sim.bins``), a filler block, not cells the grid may choose. The paper's centred
10 x 10 grid starts 160 mm in from the side walls, past those columns."""
PLATE_HALF_M = (0.105, 0.065)
"""Cup plate half sizes along the suction site's x and y (assets/suction_gripper)."""
WALL_GAP_M = 0.005
"""Plate edge to inner wall gap kept by the clamped target of an edge cell (m)."""
CARRY_CLEAR_M = 0.15
"""Top of the checked descent: the cups this far above the bin rim (m); the box bottom
crosses the rim 5 cm above it (control ExecutorConfig.clearance_m) with boxes up to
10 cm under the plate."""
DESCENT_STEP_M = 0.04
"""Spacing of the checked poses along the vertical descent (m)."""


@dataclass
class CollisionModel:
    """The arm, gripper, bin, belt and staging table of a built cell, for kinematic
    contact checks (no stepping)."""

    physics: object
    qadr: np.ndarray
    robot: set
    ignore: set

    @classmethod
    def from_env(cls, env) -> CollisionModel:
        """From a ``sim.load(...)`` environment; its boxes (parked) are ignored."""
        physics, task = env.physics, env.task
        m = physics.model.ptr
        qadr = np.array([m.jnt_qposadr[physics.bind(j).element_id] for j in task.arm.joints])
        j0 = physics.bind(task.arm.joints[0]).element_id
        root = m.body_rootid[m.jnt_bodyid[j0]]
        base_link = int(m.body_parentid[m.jnt_bodyid[j0]])
        robot = {b for b in range(m.nbody) if m.body_rootid[b] == root} - {root, base_link}
        ignore = {int(physics.bind(b.geom).element_id) for b in task.boxes}
        return cls(physics, qadr, robot, ignore)

    def hit(self, q: np.ndarray) -> str:
        """'' if the arm at ``q`` touches nothing, else 'robot geom / other geom'."""
        m, d = self.physics.model.ptr, self.physics.data.ptr
        d.qpos[self.qadr] = q
        mujoco.mj_kinematics(m, d)
        mujoco.mj_collision(m, d)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.dist > -0.002 or c.geom1 in self.ignore or c.geom2 in self.ignore:
                continue
            b1, b2 = m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]
            if (b1 in self.robot) != (b2 in self.robot):
                return f"{geom_label(m, c.geom1)} / {geom_label(m, c.geom2)}"
        return ""


def geom_label(m, g: int) -> str:
    """A geom's name for a collision message; an unnamed geom by its number and body."""
    name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g)
    if name:
        return name
    body = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[g]))
    return f"geom {g} of {body}"


def plate_target(layout: CellLayout, key: tuple[int, int, int], yaw: float) -> np.ndarray:
    """Cups' centre for cell ``key`` tool down at ``yaw``: the cell's top centre, moved
    inward (only at edge cells) until the plate clears the walls by WALL_GAP_M, and away
    from a keep-out filler that stands above the cell's top (along the axis that needs the
    smaller move), as for a box wide enough to be grasped there."""
    origin = np.array(layout.bin_origin)
    p = bin_targets(layout)[key].copy()
    ext = np.abs(np.array([[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]])) @ PLATE_HALF_M
    for a in range(2):
        lo = origin[a] + ext[a] + WALL_GAP_M
        hi = origin[a] + layout.bin_inner[a] - ext[a] - WALL_GAP_M
        p[a] = np.clip(p[a], lo, hi)
    g0, c = np.array(layout.grid_origin), layout.cell_m
    for lo_c, hi_c in layout.keep_out:
        if hi_c[2] <= key[2] + 1:  # the filler's top is at or below the cups
            continue
        b_lo, b_hi = g0[:2] + np.array(lo_c[:2]) * c, g0[:2] + np.array(hi_c[:2]) * c
        into_lo = p[:2] + ext - b_lo  # how far the plate reaches past the block's low side
        into_hi = b_hi - (p[:2] - ext)
        if np.all(into_lo > 0) and np.all(into_hi > 0):
            moves = [(into_lo[a], a, -1.0) if into_lo[a] < into_hi[a] else (into_hi[a], a, 1.0)
                     for a in range(2)]  # fmt: skip
            depth, a, sign = min(moves)
            p[a] += sign * (depth + WALL_GAP_M)
    return p


def column_descent(
    model: CollisionModel, layout: CellLayout, xy: np.ndarray, yaw: float
) -> tuple[float, str]:
    """Descend tool-down at ``yaw`` above world ``xy`` from CARRY_CLEAR_M over the rim to
    the bin floor, in DESCENT_STEP_M steps, IK warm-started along the way. Returns the
    lowest cup height (world z, m) reached with every pose above it reachable and clear,
    and why it stopped there ('ok' at the floor, 'ik', or 'collision: <pair>')."""
    floor = layout.bin_origin[2] + layout.cell_m  # cups on a one-cell box on the floor
    top = layout.bin_origin[2] + layout.bin_inner[2] + CARRY_CLEAR_M
    n = max(1, int(np.ceil((top - floor) / DESCENT_STEP_M)))
    tool, q, reached = tool_transform(), None, np.inf
    for z in np.linspace(top, floor, n + 1):
        pose = tool_down_target(np.array([xy[0], xy[1], z - layout.base_height]), yaw)
        ok = False
        if q is None:
            for s in SEEDS:
                s = s.copy()
                s[0] = float(np.arctan2(xy[1], xy[0]))
                q, ok = kin.solve_ik(pose, s, tool, iters=150)
                if ok:
                    break
        else:
            q, ok = kin.solve_ik(pose, q, tool, iters=60)
        if not ok:
            return reached, "ik"
        what = model.hit(q)
        if what:
            return reached, f"collision: {what}"
        reached = float(z)
    return reached, "ok"


def collision_reach_map(env, layout: CellLayout = DEFAULT_LAYOUT, k: int = 3, columns=None) -> dict:
    """Per bin cell, whether the cups reach its top tool-down at the radial or the
    tangential yaw (tool x toward the base, or across) by a clean vertical descent from
    above the rim (arm, gripper and walls checked for contact at every step); a cell of a
    keep-out block is listed as kept out, not unreachable (a filler stands there); per
    conveyor slot, the top-down pick of the smallest and the largest box. ``columns``
    (bin (i, j) pairs) restricts the bin part to those columns."""
    model = CollisionModel.from_env(env)
    nx, ny, _ = layout.grid
    wanted = list(itertools.product(range(nx), range(ny))) if columns is None else columns
    targets = {key: p for key, p in bin_targets(layout).items() if (key[0], key[1]) in set(wanted)}
    columns = {}
    for i, j in wanted:
        centre = targets[(i, j, 0)]
        radial = float(np.arctan2(centre[1], centre[0]))
        col = {}
        for name, yaw in (("radial", radial), ("tangential", radial + np.pi / 2)):
            xy = plate_target(layout, (i, j, 0), yaw)[:2]
            col[name] = column_descent(model, layout, xy, yaw)
        columns[(i, j)] = col
    cells, kept_out = {}, set()
    for lo, hi in layout.keep_out:
        kept_out |= set(itertools.product(*(range(a, b) for a, b in zip(lo, hi, strict=True))))
    for (i, j, kk), p in targets.items():
        if (i, j, kk) in kept_out:  # a filler block: no box goes there
            cells[f"{i},{j},{kk}"] = {"kept_out": True, "reachable": False}
            continue
        col = columns[(i, j)]
        ok = {name: z <= p[2] + 1e-6 for name, (z, _) in col.items()}
        cells[f"{i},{j},{kk}"] = {
            **{name: "ok" if ok[name] else col[name][1] for name in col},
            "reachable": any(ok.values()),
        }
    slots = {}
    for s, y in enumerate(layout.slot_y(k)):
        for h in (0.076, 0.396):
            p = np.array([layout.conveyor_x, y, layout.conveyor_height + h])
            q, ok = solve_down(p, layout)
            what = model.hit(q) if ok else ""
            slots[f"{s},{h:.3f}"] = "ik" if not ok else (f"collision: {what}" if what else "ok")
    return {
        "schema": "step-sim.reach/1",
        "layout": asdict(layout),
        "descent_top_above_rim_m": CARRY_CLEAR_M,
        "columns": {
            f"{i},{j}": {n: {"lowest_z": round(z, 4), "stop": why} for n, (z, why) in c.items()}
            for (i, j), c in columns.items()
        },
        "cells": cells,
        "slots": slots,
        "unreachable_cells": sorted(
            c for c, v in cells.items() if not v["reachable"] and not v.get("kept_out")
        ),
        "kept_out_cells": sorted(c for c, v in cells.items() if v.get("kept_out")),
        "unreachable_slots": sorted(s for s, v in slots.items() if v != "ok"),
    }


def plot(rmap: dict):
    """Figure: per bin column the number of layers reachable (of nz; kept-out cells count
    as not reachable), the count of unreachable cells and slots in the title."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    nx, ny, nz = rmap["layout"]["grid"]
    grid = np.zeros((ny, nx))
    for key, v in rmap["cells"].items():
        i, j, _ = (int(t) for t in key.split(","))
        grid[j, i] += bool(v["reachable"])
    fig, ax = plt.subplots(figsize=(6, 6))
    im = ax.imshow(grid, origin="lower", vmin=0, vmax=nz, cmap="viridis")
    for j, i in itertools.product(range(ny), range(nx)):
        ax.text(i, j, f"{int(grid[j, i])}", ha="center", va="center", fontsize=7, color="w")
    ax.set_xlabel("bin x cell (away from the robot)")
    ax.set_ylabel("bin y cell")
    bad = len(rmap["unreachable_slots"])
    ax.set_title(
        f"layers reachable tool-down, no contact (of {nz}); "
        f"unreachable cells {len(rmap['unreachable_cells'])}, slots {bad}; "
        f"kept out {len(rmap.get('kept_out_cells', []))}",
        fontsize=8,
    )
    fig.colorbar(im, ax=ax, shrink=0.8)
    return fig

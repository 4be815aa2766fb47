"""A packed bin from an episode record as a glTF scene (``.glb``), to look at in 3D.

One box mesh per placement, named ``item-<id>``, sized ``size * cell_m`` (metres; the
physical cell's ``sim.cell_m`` for a physics record, :data:`CELL_M` otherwise) at its grid
position, or at its settled pose where the record has one (``sim.final_poses``: item id
-> [x, y, z, qw, qx, qy, qz] in the bin frame, metres). Colour: the grasped face's hue
(:data:`step_sim.packing.render.FACE_COLORS`, as in the PNG), darker for taped and darker
still for labeled surfaces (:data:`SURFACE_SHADE`). Removed items (physics: a box that did
not end on target) are not in the scene. A wireframe-free floor plate of the bin's
inner footprint is added as ``bin-floor``. ``trimesh`` writes the file; it is imported
only here.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.errors import RecordError
from step_sim.files import write_bytes
from step_sim.packing.render import FACE_COLORS

CELL_M = 0.08
"""Metres per grid cell for grid-only records (the physical cell's default)."""
SURFACE_SHADE = (1.0, 0.75, 0.5)
"""RGB multiplier per surface category of the grasped face: smooth, taped, labeled."""
FLOOR_M = 0.005
"""Thickness of the bin-floor plate (m)."""


def _rgba(face: str, category: int) -> np.ndarray:
    hex_ = FACE_COLORS[face].lstrip("#")
    rgb = np.array([int(hex_[i : i + 2], 16) for i in (0, 2, 4)], float) * SURFACE_SHADE[category]
    return np.array([*np.clip(rgb, 0, 255), 255], np.uint8)


def _quat_matrix(q) -> np.ndarray:
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def record_scene(rec: dict):
    """The ``trimesh.Scene`` of a record (see the module docstring)."""
    import trimesh

    sim = rec.get("sim") or {}
    cell = float(sim.get("cell_m", CELL_M))
    poses = {int(k): v for k, v in (sim.get("final_poses") or {}).items()}
    items = {int(it["id"]): it for it in rec.get("items", [])}
    scene = trimesh.Scene()
    L, W, _ = rec["bin_size"]
    floor = trimesh.creation.box(extents=(L * cell, W * cell, FLOOR_M))
    floor.apply_translation((L * cell / 2, W * cell / 2, -FLOOR_M / 2))
    floor.visual.face_colors = (200, 200, 200, 255)
    scene.add_geometry(floor, node_name="bin-floor", geom_name="bin-floor")
    for p in rec["placements"]:
        iid = int(p["item"])
        if iid not in items:
            raise RecordError(f"placement of item {iid}, which is not in the record's items")
        size = np.asarray(p["size"], float) * cell
        box = trimesh.creation.box(extents=size)
        transform = np.eye(4)
        if iid in poses:  # where physics left it
            x, y, z, *q = poses[iid]
            transform[:3, :3] = _quat_matrix(q)
            transform[:3, 3] = (x, y, z)
        else:  # where the grid put it
            transform[:3, 3] = np.asarray(p["position"], float) * cell + size / 2
        box.visual.face_colors = _rgba(p["face"], int(items[iid]["surfaces"][p["face"]]))
        scene.add_geometry(
            box, node_name=f"item-{iid}", geom_name=f"item-{iid}", transform=transform
        )
    return scene


def export_glb(rec: dict, path: str | Path) -> Path:
    """Write ``rec``'s scene as binary glTF (atomically) and return the path."""
    return write_bytes(path, record_scene(rec).export(file_type="glb"))

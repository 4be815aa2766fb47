"""Whether the cups that fit on a face can hold a box at all, before anything moves.

One check for two users: the pick planner ranks and drops grasp candidates with it
(``PickPlanner.grasp_variants``), and a physics episode's grid masks the item-faces no
candidate holds before it plans them (:class:`CellGripFilter`, the env's ``face_filter``),
so the grid does not plan what the arm refuses.

A grasp candidate (:func:`step_sim.control.cups.grasp_candidates`) puts some cups on the
face; with those cups at the force the face's surface seals to (``seal efficiency``
times the ideal cup force), the load check (:mod:`step_sim.control.load`) says whether
the grip holds the box held as at the grasp and tool down (the two extreme orientations of
a carry) at the slowest regular speed level with ``MIN_CARRY_FACTOR``. The check depends
on the box (size, mass), the face, its surface and the cup layout only: where the box
stands or is placed does not change it (a turn about the vertical leaves the gravity load
in the tool frame as it is).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np

from step_sim.cartons import CELL_M, FACES, carton_mass, carton_size_m
from step_sim.control.cups import (
    CUP_FORCE_N,
    CUP_POSITIONS,
    GraspCandidate,
    cups_on_face,
    face_half_in_tool,
    grasp_candidates,
)
from step_sim.control.grasp import grasp_pose
from step_sim.control.load import MIN_CARRY_FACTOR, Grip, holds
from step_sim.control.measure import relative_pose
from step_sim.control.speed import SPEED_LADDER

TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
"""Tool rotation with the cups facing straight down (the place orientation)."""


def candidate_grip(
    face: str,
    p_b: np.ndarray,
    R_b: np.ndarray,
    he: np.ndarray,
    cand: GraspCandidate,
    mass_kg: float,
    efficiency: float,
) -> tuple[Grip, list[np.ndarray]] | None:
    """The grip a candidate gives on a box at (``p_b``, ``R_b``) with half extents ``he``
    (the cups on the face at ``efficiency`` of the ideal force) and the tool orientations
    to check it at; None when no cup lands on the face."""
    g_p, g_R = grasp_pose(face, p_b, R_b, he, cand.yaw_flip, cand.across, cand.shift)
    rel_p, _ = relative_pose(g_p, g_R, p_b, R_b)
    on = cups_on_face(face_half_in_tool(face, R_b, he, g_R), cand.shift)
    if not on.any():
        return None
    force = np.full(int(on.sum()), CUP_FORCE_N * float(efficiency))
    return Grip(float(mass_kg), rel_p, CUP_POSITIONS[on], force), [g_R, TOOL_DOWN]


def carriable(grip: Grip, orientations) -> bool:
    """The grip meets ``MIN_CARRY_FACTOR`` at the slowest regular rung (the bottom rung is
    a reserve, ``load.choose_level``: a grip carried there must reach the factor one rung up
    or at the reserve itself, and the reserve is the weaker bound)."""
    return holds(grip, orientations, SPEED_LADDER[-1].a_tool, MIN_CARRY_FACTOR) >= 0


def carriable_faces(
    half_extents, mass_kg: float, efficiency: Mapping[str, float], faces: Iterable[str]
) -> frozenset[str]:
    """The faces of ``faces`` by which some grasp candidate holds the box
    (:func:`carriable`); ``efficiency`` maps each face to its seal efficiency."""
    he = np.asarray(half_extents, float)
    R_b, p_b = np.eye(3), np.zeros(3)
    ok = set()
    for face in faces:
        for cand in grasp_candidates(face, R_b, he):
            g = candidate_grip(face, p_b, R_b, he, cand, mass_kg, efficiency[face])
            if g is not None and carriable(*g):
                ok.add(face)
                break
    return frozenset(ok)


@dataclass
class CellGripFilter:
    """The env's ``face_filter`` (``packing.env_types.FaceFilter``) of the suction cell: the
    faces by which some grasp candidate holds the box (:func:`carriable_faces`, cached per
    dims and surfaces).

    The executor refuses an item-face before anything moves when no cup placement that
    fits the face holds the box at the slowest speed. That refusal depends on the box's
    size, mass and surfaces only, so the grid can know it up front and plan only what the
    cell can do, as an integrator's pattern planner knows its gripper
    (``tests/control/test_grip_check.py`` compares the two on boxes on the belt). A
    physics episode's grid-only twin (``Episode.play_grid``) uses the same filter, so grid
    and physics are compared on the same problem."""

    cell_m: float = CELL_M
    """Grid cell edge (m): box size and mass as the cell builds them (``step_sim.cartons``)."""
    name: str = "cell-grip"
    """Recorded in the episode record's ``env.face_filter``."""
    _cache: dict = field(default_factory=dict, repr=False)

    def allowed(self, item) -> frozenset[str]:
        from step_sim.sim.gripper import SealModel

        key = (tuple(int(d) for d in item.dims), tuple(sorted(item.surfaces.items())))
        if key not in self._cache:
            seal = SealModel()  # the cell's seal model (sim.load builds it with the default)
            eff = {f: seal.efficiency(int(item.surfaces[f])) for f in FACES}
            he = carton_size_m(key[0], self.cell_m) / 2
            self._cache[key] = carriable_faces(he, carton_mass(key[0], self.cell_m), eff, FACES)
        return self._cache[key]

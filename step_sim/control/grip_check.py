"""Whether the cups that fit on a face can hold a box at all, before anything moves.

One check for two users: the pick planner ranks and drops grasp candidates with it
(``PickPlanner.grasp_variants``), and a physics episode's grid masks the item-faces no
candidate holds before it plans them (:class:`CellGripFilter`, the env's ``face_filter``),
so the grid does not plan what the arm refuses.

A grasp candidate (:func:`step_sim.control.cups.grasp_candidates`) puts some cups on the
face; with those cups at the force the face's surface seals to (``seal efficiency``
times the ideal cup force), the load check (:mod:`step_sim.control.load`) says whether
the grip holds the box at the slowest carry (the ladder's bottom rung, or the creep floor
where the grid offers creeps) with ``MIN_CARRY_FACTOR`` at
every tool orientation of the carry: at the grasp, along the reorientation that turns the
grasped face up (:func:`reorient_rotations`) and tool down. The orientations in between
matter: a side-face grip on one row of cups peels most part-way through the turn (measured:
two front-face grips that held at the grasp and tool down reached safety factor 0.90 and
0.66 along their turn, were found too weak only after the cups had sealed, and the vacuum
had pulled the box off its pose). The pick planner checks each candidate along its planned
loaded path before anything moves (:func:`carry_rotations`, the orientations the carrier's
load check reads after the seal); the grid's mask (:class:`CellGripFilter`) checks the turn
to each place orientation the grid may ask for (the face up, either 90 deg rotation, and
the 180 deg twin the planner may take instead). The check depends on the box (size, mass),
the face, its surface, the cup layout and the box's rotation where it is picked (the belt
yaws every box alike): where it stands does not change it, and neither does a turn about
the vertical at the grasp or the place (it leaves the gravity load in the tool frame as it
is), but the turn between them does.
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
from step_sim.control.grasp import grasp_pose, place_rotation, rot_z
from step_sim.control.load import MIN_CARRY_FACTOR, Grip, holds
from step_sim.control.measure import relative_pose
from step_sim.control.motion import interpolate_poses
from step_sim.control.speed import CREEP_A_TOOL, SPEED_LADDER
from step_sim.sim.conveyor import BOX_YAW

TOOL_DOWN = np.diag([1.0, -1.0, -1.0])
"""Tool rotation with the cups facing straight down (the place orientation)."""


BOTTOM_A_TOOL = SPEED_LADDER[-1].a_tool
"""Tool acceleration (m/s^2) of the ladder's bottom rung: the slowest carry the face mask
offers while an item has a face carried at ladder speed (:class:`CellGripFilter`)."""

REORIENT_STEPS = 12
"""Box orientations along a reorientation (``paths.loaded_path`` interpolates the turn in
as many steps)."""
CARRY_CHECKS = 12
"""About how many of a loaded path's tool orientations the load check reads (every
``len // CARRY_CHECKS``-th, and the last)."""


def carry_rotations(tool_wps) -> list[np.ndarray]:
    """The tool rotations the load check reads along a loaded path (``tool_wps``: lists of
    (position, rotation) tool poses, one list per segment): every ``len // CARRY_CHECKS``-th
    and the last. The pick planner reads them on the predicted path, the carrier on the
    path re-planned for the box as it sits in the cups."""
    rots = [R for wp in tool_wps for _, R in wp]
    step = max(1, len(rots) // CARRY_CHECKS)
    return rots[::step] + rots[-1:]


def reorient_rotations(R_b: np.ndarray, dest_R: np.ndarray, g_R: np.ndarray) -> list[np.ndarray]:
    """Tool rotations while a box held at tool rotation ``g_R`` turns from ``R_b`` to
    ``dest_R`` (the box turns along the geodesic, as in ``paths.loaded_path``)."""
    box_in_tool = np.asarray(R_b).T @ np.asarray(g_R)
    zero = np.zeros(3)
    turn = interpolate_poses((zero, R_b), (zero, dest_R), REORIENT_STEPS)
    return [np.asarray(g_R)] + [R @ box_in_tool for _, R in turn]


def place_rotations(face: str) -> list[np.ndarray]:
    """Box rotations (world, bin axes along the world's) that set ``face`` up: either 90 deg
    rotation the grid may choose and each one's twin turned 180 deg about the vertical."""
    out = []
    for rotated in (False, True):
        R = place_rotation(face, rotated)
        out.append((R, rot_z(np.pi) @ R))
    return out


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


TILT_TOLERANCE_DEG = 5.0
"""How far (deg) the box may hang tilted in the cups, about either axis of the plate,
for a predicted grip to count as carriable. A sealed grip is not rigid: a box on one row
of cups swings about the row. Measured: every grip the cell refused after the cups had
sealed in the round-23 episodes (15, all tall boxes on a one-row top grip: 1 x 5 x 5 taped,
1 x 4 x 5 labelled) was predicted at safety factor 1.49 / 1.37 and reached 0.96-0.97 /
0.88-0.90 once sealed, the factors the prediction gives at a 4 and 3.5-4 deg tilt. Applied
to one-row grips only (:func:`one_row`): no grip on two rows was refused after the seal."""


def _tilted(orientations, deg: float) -> list[np.ndarray]:
    """The orientations and each one turned by +-``deg`` about the tool's x and y axes."""
    t = np.radians(deg)
    c, s = np.cos(t), np.sin(t)
    turns = [np.array([[1, 0, 0], [0, c, -k * s], [0, k * s, c]]) for k in (1, -1)]
    turns += [np.array([[c, 0, k * s], [0, 1, 0], [-k * s, 0, c]]) for k in (1, -1)]
    return [np.asarray(R) for R in orientations] + [R @ T for R in orientations for T in turns]


def one_row(grip: Grip) -> bool:
    """Whether the grip's cups stand on one line (one cup, or one row): a hinge the box
    can swing about, where cups in two rows hold it square."""
    xy = np.asarray(grip.cups_xy, float)
    if len(xy) < 2:
        return True
    return bool(np.linalg.svd(xy - xy.mean(0), compute_uv=False)[-1] < 1e-3)


def carriable(grip: Grip, orientations, a_tool: float = BOTTOM_A_TOOL) -> bool:
    """The grip meets ``MIN_CARRY_FACTOR`` at tool acceleration ``a_tool`` (default the
    ladder's bottom rung, the slowest carry of the default cell; ``speed.CREEP_A_TOOL``, the
    floor of the creep below it, where the grid offers creeps, ``load.choose_level``) at
    every orientation; a
    grip on one row of cups (:func:`one_row`) also with the box tilted up to
    ``TILT_TOLERANCE_DEG`` in the cups."""
    rots = _tilted(orientations, TILT_TOLERANCE_DEG) if one_row(grip) else orientations
    return holds(grip, rots, a_tool, MIN_CARRY_FACTOR) >= 0


def carriable_faces(
    half_extents,
    mass_kg: float,
    efficiency: Mapping[str, float],
    faces: Iterable[str],
    R_b: np.ndarray | None = None,
    a_tool: float = BOTTOM_A_TOOL,
) -> frozenset[str]:
    """The faces of ``faces`` by which the box can be carried to every place orientation
    the grid may choose (:func:`place_rotations`: for each rotation, to it or to its twin),
    each by some grasp candidate that holds (:func:`carriable`) along the turn
    (:func:`reorient_rotations`) from ``R_b``, the box's rotation where it is picked (the
    belt's, ``sim.conveyor.BOX_YAW`` about the vertical, by default); ``efficiency`` maps
    each face to its seal efficiency; ``a_tool`` the carry's acceleration (:func:`carriable`)."""
    he = np.asarray(half_extents, float)
    R_b = rot_z(BOX_YAW) if R_b is None else np.asarray(R_b, float)
    ok = set()
    for face in faces:
        grips = carriable_grips(face, he, mass_kg, efficiency[face], R_b, a_tool)
        if holds_every_place(grips, R_b, face, a_tool):
            ok.add(face)
    return frozenset(ok)


def carriable_grips(
    face: str, he, mass_kg: float, efficiency: float, R_b, a_tool: float = BOTTOM_A_TOOL
) -> list:
    """The (Grip, orientations) of the grasp candidates on ``face`` of a box with half
    extents ``he`` at rotation ``R_b`` that hold it at the grasp and tool down
    (:func:`carriable`), the face sealing at ``efficiency``."""
    out = []
    for cand in grasp_candidates(face, R_b, he):
        g = candidate_grip(face, np.zeros(3), R_b, he, cand, mass_kg, efficiency)
        if g is not None and carriable(*g, a_tool):
            out.append(g)
    return out


def holds_every_place(grips, R_b: np.ndarray, face: str, a_tool: float = BOTTOM_A_TOOL) -> bool:
    """Whether some grip of ``grips`` (:func:`carriable_grips`) carries the box from
    ``R_b`` to each place orientation the grid may choose for ``face``
    (:func:`place_rotations`: to it or to its twin)."""
    return bool(grips) and all(
        held_to(grips, R_b, R, a_tool) or held_to(grips, R_b, twin, a_tool)
        for R, twin in place_rotations(face)
    )


def held_to(grips, R_b: np.ndarray, dest_R: np.ndarray, a_tool: float = BOTTOM_A_TOOL) -> bool:
    """Whether some grip of ``grips`` ((Grip, orientations) at the grasp) holds the box
    through its turn from ``R_b`` to ``dest_R``."""
    return any(
        carriable(grip, reorient_rotations(R_b, dest_R, rots[0]) + rots[1:], a_tool)
        for grip, rots in grips
    )


@dataclass
class CellGripFilter:
    """The env's ``face_filter`` (``packing.face_filter.FaceFilter``) of the suction cell: the
    faces by which some grasp candidate holds the box (:func:`carriable_faces`, cached per
    dims and surfaces).

    The executor refuses an item-face before anything moves when no cup placement that
    fits the face holds the box at the slowest carry it plans for (the bottom rung, or the
    creep floor for an action offered at a creep). That refusal depends on the box's
    size, mass and surfaces only, so the grid can know it up front and plan only what the
    cell can do, as an integrator's pattern planner knows its gripper
    (``tests/control/test_grip_check.py`` compares the two on boxes on the belt). A
    physics episode's grid-only twin (``Episode.play_grid``) uses the same filter, so grid
    and physics are compared on the same problem."""

    cell_m: float = CELL_M
    """Grid cell edge (m): box size and mass as the cell builds them (``step_sim.cartons``)."""
    name: str = "cell-grip"
    """Recorded in the episode record's ``env.face_filter``; with a ``seal_scale`` other
    than 1 the default name says it (``cell-grip-seal0.7``)."""
    seal_scale: float = 1.0
    """The cell's seal model: ``sim.gripper.SealModel.scaled(seal_scale)``, the one the
    episode's cell is built with (``EpisodeSpec.seal_scale``), so mask and cell agree."""
    creep: bool = False
    """Offer an item's faces at a creep where none is carried at ladder speed (the default
    name then says so: ``cell-grip-creep``); False: such an item has no face and goes down
    the reject lane on arrival (``EpisodeSpec.cell_creep``)."""
    _cache: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        from step_sim.sim.gripper import SealModel

        self._seal = SealModel.scaled(self.seal_scale)  # range-checked, one line
        self.seal_scale = float(self.seal_scale)
        if self.seal_scale != 1.0 and self.name == "cell-grip":
            self.name = f"cell-grip-seal{self.seal_scale:g}"
        if self.creep and self.name.startswith("cell-grip"):
            self.name = f"{self.name}-creep"

    def allowed(self, item, faces: frozenset[str] = frozenset(FACES)) -> frozenset[str]:
        """Of ``faces``, those the cell carries ``item`` by at ladder speed
        (:meth:`at_speed`); where that leaves none, those it carries by at a creep
        (:meth:`carried`, ``speed.creep``), the cell's last resort before the reject lane:
        a creep is several times slower and the cost table prices the face at its ladder
        speed, so it is not offered where a face carried at ladder speed is."""
        fast = self.at_speed(item, faces)
        return fast if fast or not self.creep else self.carried(item, faces)

    def last_resort(self, item, faces: frozenset[str] = frozenset(FACES)) -> bool:
        """Whether :meth:`allowed` offers ``item`` only at a creep (none of ``faces`` is
        carried at ladder speed): the env diverts it once it fits nowhere."""
        return self.creep and not self.at_speed(item, faces)

    def at_speed(self, item, faces: frozenset[str] = frozenset(FACES)) -> frozenset[str]:
        """Of ``faces``, those some grip carries ``item`` by at the ladder's bottom rung."""
        return self._faces(item, faces, BOTTOM_A_TOOL)

    def carried(self, item, faces: frozenset[str] = frozenset(FACES)) -> frozenset[str]:
        """Of ``faces``, those some grip carries ``item`` by at all (at the creep floor):
        the faces the executor's pick planner keeps candidates for."""
        return self._faces(item, faces, CREEP_A_TOOL)

    def _faces(self, item, faces, a_tool: float) -> frozenset[str]:
        """Of ``faces``, those carried at ``a_tool`` (each face checked once per item
        size, surfaces and acceleration)."""
        dims = tuple(int(d) for d in item.dims)
        surfaces = tuple(sorted(item.surfaces.items()))
        out = set()
        for face in faces:
            key = (dims, surfaces, a_tool, face)
            if key not in self._cache:
                eff = {face: self._seal.efficiency(int(item.surfaces[face]))}
                he = carton_size_m(dims, self.cell_m) / 2
                mass = carton_mass(dims, self.cell_m)
                self._cache[key] = bool(carriable_faces(he, mass, eff, [face], a_tool=a_tool))
            if self._cache[key]:
                out.add(face)
        return frozenset(out)

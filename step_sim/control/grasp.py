"""Grasp and place poses from box and face geometry (frames as in docs/design.md).

Box frame: l along x, w along y, h along z; faces by outward normal: top +z, front -y,
back +y, left -x, right +x. The suction site's +z axis points out of the cups, so a
grasp puts site z = -(face normal) at the face centre. In the bin the grasped face ends
on top and the box's extents follow the packing mapping: top -> (l, w, h), front/back ->
(l, h, w), left/right -> (w, h, l), ``rotated`` swapping the first two. The place pose
of the tool follows from the box-in-tool transform measured when the grasp closed, so
whatever the box did in the cups is accounted for.
"""

from __future__ import annotations

import itertools

import numpy as np

from step_sim.errors import unknown_name

FACE_NORMALS: dict[str, np.ndarray] = {
    "top": np.array([0.0, 0.0, 1.0]),
    "front": np.array([0.0, -1.0, 0.0]),
    "back": np.array([0.0, 1.0, 0.0]),
    "left": np.array([-1.0, 0.0, 0.0]),
    "right": np.array([1.0, 0.0, 0.0]),
}
# box axes that end along bin (x, y, z) for each face (the packing size mapping)
_AXES_ORDER = {
    "top": (0, 1, 2),
    "front": (0, 2, 1),
    "back": (0, 2, 1),
    "left": (1, 2, 0),
    "right": (1, 2, 0),
}


def _check_face(face: str) -> None:
    if face not in FACE_NORMALS:
        raise unknown_name("face", face, FACE_NORMALS)


def _rotations() -> list[np.ndarray]:
    """The 24 proper rotations that map axes onto axes."""
    out = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            R = np.zeros((3, 3))
            for col, (row, s) in enumerate(zip(perm, signs, strict=True)):
                R[row, col] = s
            if np.linalg.det(R) > 0:
                out.append(R)
    return out


_ROTS = _rotations()


def place_rotation(face: str, rotated: bool = False) -> np.ndarray:
    """Box-to-bin rotation: ``face`` up and extents in the packing order.

    Of the two candidates (180 deg about the vertical apart) the one with the smaller
    rotation angle from the conveyor orientation is returned (less wrist travel).
    """
    _check_face(face)
    order = _AXES_ORDER[face]
    if rotated:
        order = (order[1], order[0], order[2])
    best, best_angle = None, np.inf
    for R in _ROTS:
        if not np.allclose(R @ FACE_NORMALS[face], [0, 0, 1]):
            continue
        # bin axis i must hold box axis order[i]
        if not all(abs(R[i, order[i]]) == 1.0 for i in range(3)):
            continue
        angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
        if angle < best_angle - 1e-9:
            best, best_angle = R, angle
    assert best is not None
    return best


PLATE_HALF_M = (0.105, 0.065)
"""Half sizes of the gripper's cup plate along the suction site's x and y (m), as in
assets/suction_gripper (the plate geom; the cup lips reach 0.09 / 0.06)."""


def plate_overhang(face: str, box_R, half_extents, tool_R) -> tuple[float, float]:
    """How far the cup plate reaches past ``face`` on each side along tool x and y (m),
    for a centred grasp with tool orientation ``tool_R``; 0 where the face is larger."""
    R = np.asarray(box_R, float).reshape(3, 3)
    ext = np.abs(R) @ np.asarray(half_extents, float)  # world half extents of the box
    n = R @ FACE_NORMALS[face]
    out = []
    for k, half in enumerate(PLATE_HALF_M):
        axis = np.asarray(tool_R)[:, k]
        face_half = float(np.abs(axis - (axis @ n) * n) @ ext)
        out.append(max(0.0, half - face_half))
    return out[0], out[1]


def grasp_pose(
    face: str,
    box_pos,
    box_R,
    half_extents,
    yaw_flip: bool = False,
    across: bool = False,
    shift=(0.0, 0.0),
) -> tuple[np.ndarray, np.ndarray]:
    """Site pose (world) that puts the cup plate on the centre of ``face``.

    Site z points into the box; site x runs along the face's longer in-plane axis (so
    the 2 x 3 cup plate lies along the face); ``yaw_flip`` turns the plate 180 deg,
    ``across`` 90 deg (plate across the face: fewer cups on a long narrow face, but the
    plate stays inside a small box's outline, e.g. next to a bin wall). ``shift`` moves
    the grasp point off the centre along site x and y (m): a plate larger than the face
    can then end flush with the face's edge on one side (next to a wall or a neighbour)
    and overhang only on the other, at the price of the cups that leave the face.
    """
    _check_face(face)
    R = np.asarray(box_R, float).reshape(3, 3)
    he = np.asarray(half_extents, float)
    n = FACE_NORMALS[face]
    axis = int(np.argmax(np.abs(n)))
    in_plane = [i for i in range(3) if i != axis]
    long_ax = max(in_plane, key=lambda i: he[i])
    if across:
        long_ax = in_plane[0] if long_ax == in_plane[1] else in_plane[1]
    z = -(R @ n)
    x = R[:, long_ax] * (-1.0 if yaw_flip else 1.0)
    y = np.cross(z, x)
    pos = np.asarray(box_pos, float) + R @ (n * he[axis]) + shift[0] * x + shift[1] * y
    return pos, np.column_stack([x, y, z])


def tool_pose_for_box(
    box_pos, box_R, box_in_tool_p, box_in_tool_R
) -> tuple[np.ndarray, np.ndarray]:
    """Tool pose that puts the box at (box_pos, box_R) given the grasp transform."""
    R_tool = np.asarray(box_R).reshape(3, 3) @ np.asarray(box_in_tool_R).reshape(3, 3).T
    return np.asarray(box_pos) - R_tool @ np.asarray(box_in_tool_p), R_tool


def rot_z(angle: float) -> np.ndarray:
    """Rotation about world z by ``angle`` (rad)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

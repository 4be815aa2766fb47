import numpy as np
import pytest

from step_sim.control.grasp import (
    FACE_NORMALS,
    grasp_pose,
    place_rotation,
    rot_z,
    tool_pose_for_box,
)
from step_sim.errors import UnknownNameError

# the packing size mapping (docs/design.md), written out independently
EXPECTED = {
    "top": (0, 1, 2),
    "front": (0, 2, 1),
    "back": (0, 2, 1),
    "left": (1, 2, 0),
    "right": (1, 2, 0),
}


@pytest.mark.parametrize("face", list(FACE_NORMALS))
@pytest.mark.parametrize("rotated", [False, True])
def test_place_rotation_puts_face_up_and_matches_size_mapping(face, rotated):
    dims = np.array([2.0, 3.0, 5.0])
    R = place_rotation(face, rotated)
    assert np.isclose(np.linalg.det(R), 1.0)
    np.testing.assert_allclose(R @ FACE_NORMALS[face], [0, 0, 1])
    extents = np.abs(R) @ dims
    want = dims[list(EXPECTED[face])]
    if rotated:
        want = want[[1, 0, 2]]
    np.testing.assert_allclose(extents, want)


@pytest.mark.parametrize("face", list(FACE_NORMALS))
def test_grasp_pose_on_face_centre_pointing_in(face):
    box_R = rot_z(0.3)
    he = np.array([0.2, 0.1, 0.15])
    p, R = grasp_pose(face, [1.0, 0.5, 0.4], box_R, he)
    assert np.isclose(np.linalg.det(R), 1.0)
    n_world = box_R @ FACE_NORMALS[face]
    np.testing.assert_allclose(R[:, 2], -n_world, atol=1e-12)
    # the face centre is on the box surface, offset from the centre by the half extent
    d = p - np.array([1.0, 0.5, 0.4])
    assert np.isclose(d @ n_world, he[np.argmax(np.abs(FACE_NORMALS[face]))])


def test_tool_pose_roundtrip():
    box_p, box_R = np.array([0.3, 0.2, 0.1]), rot_z(1.0)
    rel_p, rel_R = np.array([0, 0, 0.12]), place_rotation("front")
    p_t, R_t = tool_pose_for_box(box_p, box_R, rel_p, rel_R)
    np.testing.assert_allclose(p_t + R_t @ rel_p, box_p)
    np.testing.assert_allclose(R_t @ rel_R, box_R)


def test_unknown_face():
    with pytest.raises(UnknownNameError, match="front"):
        place_rotation("bottom")


def test_plate_overhang_and_shifted_grasp():
    from step_sim.control.grasp import PLATE_HALF_M, plate_overhang

    he = np.array([0.038, 0.038, 0.118])  # 1 x 1 x 3 cells less clearance
    p, R = grasp_pose("top", [0.0, 0.0, 0.0], np.eye(3), he)
    ox, oy = plate_overhang("top", np.eye(3), he, R)
    assert ox == pytest.approx(PLATE_HALF_M[0] - 0.038) and oy == pytest.approx(
        PLATE_HALF_M[1] - 0.038
    )
    # a face larger than the plate: no overhang
    assert plate_overhang("top", np.eye(3), [0.2, 0.2, 0.1], R) == (0.0, 0.0)
    # the shift moves the grasp point in the face plane along site x / y
    p2, R2 = grasp_pose("top", [0.0, 0.0, 0.0], np.eye(3), he, shift=(ox, -oy))
    np.testing.assert_allclose(R2, R)
    np.testing.assert_allclose(p2 - p, ox * R[:, 0] - oy * R[:, 1])
    assert (p2 - p) @ R[:, 2] == pytest.approx(0.0)

"""Cup placement (control/cups.py), checked by hand against the 2 x 3 cup layout
(pitch 70 mm along the plate's x, 80 mm along y, cup0..2 at y = -40 mm)."""

import numpy as np

from step_sim.control.cups import cups_on_face, face_half_in_tool, grasp_candidates
from step_sim.control.grasp import grasp_pose

CELL_FACE = 0.076 / 2  # a one-cell face: 80 mm cell minus the 4 mm clearance


def half_extents(dims):
    return (np.asarray(dims, float) * 0.08 - 0.004) / 2


def test_one_cell_face_centred_gets_the_two_middle_cups():
    on = cups_on_face((CELL_FACE, CELL_FACE))
    # the middle column (x = 0, y = +-40 mm: 2 mm past the 38 mm edge, within the lip's
    # 4 mm) seals; the outer columns at x = +-70 mm are off the face
    assert on.tolist() == [False, True, False, False, True, False]


def test_one_cell_face_half_pitch_shift_gets_four_cups():
    on = cups_on_face((CELL_FACE, CELL_FACE), shift=(0.035, 0.0))
    # cups at x = -35 and +35 mm (columns -70 and 0 shifted), y = +-40 mm
    assert on.tolist() == [True, True, False, True, True, False]
    best = grasp_candidates("top", np.eye(3), half_extents((1, 1, 1)))[0]
    assert best.cups == 4 and abs(best.shift[0]) == 0.035 and best.shift[1] == 0.0


def test_large_face_keeps_the_centred_grasp_first():
    cands = grasp_candidates("top", np.eye(3), half_extents((3, 3, 3)))
    # the plate fits the face both ways: no shift adds a cup or moves an overhang
    assert [(c.cups, c.shift) for c in cands] == [(6, (0.0, 0.0))] * 4


def test_low_side_face_has_a_fallback_with_the_plate_lifted():
    # a box one cell high, grasped by its front face: the centred plate reaches 65 mm
    # below the face centre, 38 mm above the table; shifted by half the 80 mm pitch one
    # row of three cups stays on the face and the plate clears the table
    cands = grasp_candidates("front", np.eye(3), half_extents((3, 3, 1)))
    lifted = [c for c in cands if not c.across and abs(c.shift[1]) == 0.04]
    assert lifted and all(c.cups == 3 for c in lifted)


def test_narrow_face_puts_the_plate_along_it():
    # a 1 x 3 top face: along it six cups (y = +-40 mm within 38 + 4 mm), across it two
    he = half_extents((3, 1, 2))
    cands = grasp_candidates("top", np.eye(3), he)
    assert (cands[0].cups, cands[0].across) == (6, False)
    assert max(c.cups for c in cands if c.across and c.shift == (0.0, 0.0)) == 2


def test_face_half_follows_the_tool_axes():
    he = half_extents((3, 1, 2))
    _, R = grasp_pose("front", np.zeros(3), np.eye(3), he)
    hx, hy = face_half_in_tool("front", np.eye(3), he, R)
    # front face spans x (0.236 m) and z (0.156 m); the plate's x runs along the longer
    assert np.isclose(hx, 0.118) and np.isclose(hy, 0.078)

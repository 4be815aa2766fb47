"""The staging detour's set-down turns (control/staging.py)."""

import numpy as np
import pytest

from step_sim.control.grasp import FACE_NORMALS, rot_z
from step_sim.control.staging import TURNS, presenting_turns

TABLE = np.array([0.05, -0.95, 0.5])  # the cell's staging table, on the robot's right
BASE = np.zeros(3)


@pytest.mark.parametrize(
    "face, first",
    [("left", -np.pi / 2), ("right", np.pi / 2), ("front", np.pi), ("back", 0.0)],
)
def test_the_turn_that_faces_the_wanted_face_to_the_robot_comes_first(face, first):
    turns = presenting_turns(np.eye(3), face, TABLE, BASE)
    assert sorted(turns) == sorted(TURNS)
    assert turns[0] == pytest.approx(first)
    # the turn that points the face away from the robot comes last
    to_base = (BASE - TABLE)[:2] / np.linalg.norm((BASE - TABLE)[:2])
    assert (rot_z(turns[-1]) @ FACE_NORMALS[face])[:2] @ to_base < -0.99


def test_a_face_pointing_up_keeps_the_order():
    assert presenting_turns(np.eye(3), "top", TABLE, BASE) == list(TURNS)


def test_a_tilted_box_is_set_down_level_and_an_upright_one_as_it_is():
    from step_sim.control.paths import UP
    from step_sim.control.staging import LEVEL_DEG, levelled

    assert np.array_equal(levelled(np.eye(3), "top"), np.eye(3))
    a = np.radians(LEVEL_DEG / 2)  # within the tolerance: as held
    tilt_small = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    assert np.array_equal(levelled(tilt_small, "top"), tilt_small)
    # a box settled 40 deg tilted about x, then turned 30 deg about the vertical
    t, y = np.radians(40.0), np.radians(30.0)
    R = rot_z(y) @ np.array([[1, 0, 0], [0, np.cos(t), -np.sin(t)], [0, np.sin(t), np.cos(t)]])
    up = max(FACE_NORMALS, key=lambda f: (R @ FACE_NORMALS[f]) @ UP)
    assert up == "top"
    L = levelled(R, up)
    assert np.allclose(L @ L.T, np.eye(3)) and np.linalg.det(L) == pytest.approx(1.0)
    assert L @ FACE_NORMALS["top"] == pytest.approx(UP)
    # the least rotation: the box keeps its heading about the vertical
    heading = (L @ np.array([1.0, 0.0, 0.0]))[:2]
    assert np.arctan2(heading[1], heading[0]) == pytest.approx(y)
    # a box on its side is levelled onto the face that points up
    b = np.radians(20.0)
    tilt_y = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    side = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]]) @ tilt_y
    up = max(FACE_NORMALS, key=lambda f: (side @ FACE_NORMALS[f]) @ UP)
    assert up != "top" and levelled(side, up) @ FACE_NORMALS[up] == pytest.approx(UP)

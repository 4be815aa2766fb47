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

"""PhysicsCell's one-call measurements against its single accessors."""

import numpy as np
import pytest

from step_sim.packing import FACES
from step_sim.sim.boxes import BoxSpec

from .scene_fixture import build


@pytest.fixture(scope="module")
def two_boxes():
    specs = [BoxSpec(i, (3, 3, 3), dict.fromkeys(FACES, 0)) for i in range(2)]
    cell = build(specs)
    cell.step(cell.arm_q())  # settle contacts once
    return cell


def test_carry_errors_measure_what_the_single_accessors_give(two_boxes):
    from step_sim.control._monitor_kernel import rigid_velocity, slip_turn_lag
    from step_sim.control.measure import relative_pose

    cell = two_boxes
    q = cell.arm_q()
    cell.set_vacuum(True)
    for _ in range(5):  # moving: nonzero velocities
        cell.step(q + 0.02)
    p_t, R_t = cell.tool_pose()
    p_b, R_b = cell.box_pose(0)
    # a grasp reference 30 mm and a few degrees off where the box is in the tool now
    ref_p, ref_R = (np.ascontiguousarray(x, float) for x in relative_pose(
        p_t + [0.03, 0.0, 0.0], R_t @ np.array([[1, 0, 0], [0, 0.99, -0.141], [0, 0.141, 0.99]]),
        p_b, R_b,
    ))  # fmt: skip
    got = cell.carry_errors(0, ref_p, ref_R)
    v_t, w_t = cell.tool_velocity()
    v_rigid = rigid_velocity(v_t, w_t, p_t, p_b)
    want = (*slip_turn_lag(p_t, R_t, p_b, R_b, ref_p, ref_R, v_rigid, cell.box_velocity(0)),
            cell.sealed_cups())  # fmt: skip
    cell.set_vacuum(False)
    assert min(want[:3]) > 1e-3  # slip, turn and lag all measured, none trivially zero
    assert got == want


def test_run_or_ids_gives_a_slice_only_for_one_ascending_run():
    from step_sim.control.physics_cell import _run_or_ids

    assert _run_or_ids(np.array([4, 5, 6])) == slice(4, 7)
    assert isinstance(_run_or_ids(np.array([4, 6, 7])), np.ndarray)
    assert isinstance(_run_or_ids(np.array([5, 4])), np.ndarray)
    assert isinstance(_run_or_ids(np.array([], int)), np.ndarray)

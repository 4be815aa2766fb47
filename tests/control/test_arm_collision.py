"""The arm's planning collision check (control/arm_collision.py, the cell's ``collision``
part): a carried box, and the planning model against the legacy whole-model check."""

import numpy as np
import pytest

from step_sim.control.arm_collision import PlanningModel
from step_sim.packing import FACES
from step_sim.sim.boxes import BoxSpec

from .scene_fixture import build


@pytest.fixture(scope="module")
def cell():
    # boxes touching each other on the pick table: box-box contacts the legacy check walks
    specs = [BoxSpec(i, (3, 3, 3), dict.fromkeys(FACES, i % 3)) for i in range(3)]
    c = build(specs)
    for _ in range(50):
        c.step(c.arm_q())
    return c


DOWN = np.diag([1.0, -1.0, -1.0])
"""Tool orientation pointing the cups down (+z of the tool = world -z)."""


def _carry_over(cell, overlap_m: float):
    """Joint configuration and box-in-tool pose that hold box 0 over box 1, the carried
    box's bottom ``overlap_m`` into box 1's top."""
    p1, R1 = cell.box_pose(1)
    h = 2 * cell.box_half_extents(0)[2]
    centre = p1 + np.array([0.0, 0.0, h - overlap_m])
    tool_p = centre + np.array([0.0, 0.0, h / 2])
    R0 = cell.box_pose(0)[1]
    held = (np.array([0.0, 0.0, h / 2]), DOWN.T @ R0)
    res = cell.ik.solve_multi(tool_p, DOWN, [cell.arm_q(), cell.ik.posture])
    assert res.converged
    return res.q, held


def test_a_carried_box_swept_into_a_neighbour_collides(cell):
    q, held = _carry_over(cell, 0.03)
    assert not cell.arm_collides(q, 0)  # the arm alone is clear up there
    assert cell.arm_collides(q, 0, held)
    assert "carried box" in cell.collision.last_collision and cell.collision.carried_collision
    assert 1 in cell.collision.last_collision_boxes


def test_a_carried_box_flush_with_a_neighbour_is_clear(cell):
    q, held = _carry_over(cell, 0.004)
    assert not cell.arm_collides(q, 0, held)


def _answer(cell, fast: bool, q, box, held, clearance):
    check = cell.collision
    saved = check.planning
    check.planning = saved if fast else None
    try:
        hit = cell.arm_collides(q, box, held, clearance)
    finally:
        check.planning = saved
    diag = (check.last_collision, check.last_collision_boxes, check.carried_collision)
    return (hit, *diag) if hit else (hit,)


def test_the_planning_model_gives_the_legacy_answers(cell):
    assert cell.collision.planning is not None
    rng = np.random.default_rng(0)
    q0 = cell.arm_q()
    p1, R1 = cell.box_pose(1)
    held = (np.array([0.0, 0.0, 0.12]), np.eye(3))
    hits = 0
    for k in range(300):
        q = q0 + rng.normal(0.0, 0.6, 6)
        box = (None, 0, 1)[k % 3]
        h = held if box is not None and k % 2 else None
        clearance = (0.0, 0.01)[k % 2]
        fast = _answer(cell, True, q, box, h, clearance)
        assert fast == _answer(cell, False, q, box, h, clearance)
        hits += fast[0]
    assert 20 < hits < 280  # both answers occur


def test_the_physics_model_is_left_as_it_was(cell):
    m = cell.m
    before = (m.geom_contype.copy(), m.geom_conaffinity.copy(), m.geom_margin.copy())
    cell.arm_collides(cell.arm_q(), 0, (np.zeros(3), np.eye(3)), 0.02)
    assert all(
        np.array_equal(a, b)
        for a, b in zip(before, (m.geom_contype, m.geom_conaffinity, m.geom_margin), strict=True)
    )
    pm = cell.collision.planning.model
    boxes = cell._box_geom
    assert set(pm.geom_contype[boxes]) == {PlanningModel.BOX_TYPE}
    assert np.array_equal(pm.geom_margin, m.geom_margin)  # the clearance is undone


def test_a_tuple_of_boxes_ignores_each_of_them(cell):
    # boxes 0-2 touch each other on the table: press the plate down onto box 1's top so
    # that it meets box 1 and perhaps its neighbours; ignoring all that it meets clears it
    from step_sim.control.free_moves import resting_against

    p1, _ = cell.box_pose(1)
    top = p1 + np.array([0.0, 0.0, cell.box_half_extents(1)[2] - 0.01])
    res = cell.ik.solve_multi(top, DOWN, [cell.arm_q(), cell.ik.posture])
    assert res.converged and cell.arm_collides(res.q, None)
    rng = np.random.default_rng(1)
    for q in [cell.arm_q(), *(cell.arm_q() + rng.normal(0.0, 0.6, 6) for _ in range(40))]:
        for b in (0, 1):
            assert cell.arm_collides(q, (b,)) == cell.arm_collides(q, b)
    boxes = resting_against(cell, res.q)
    assert boxes is not None and 1 in boxes
    assert not cell.arm_collides(res.q, boxes)
    assert resting_against(cell, cell.ik.posture) is None

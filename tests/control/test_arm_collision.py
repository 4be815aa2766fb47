"""The planning model's collision check against the legacy whole-model check."""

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


def _answer(cell, fast: bool, q, box, held, clearance):
    saved = cell._planning
    cell._planning = saved if fast else None
    try:
        hit = cell.arm_collides(q, box, held, clearance)
    finally:
        cell._planning = saved
    diag = (cell.last_collision, cell.last_collision_boxes, cell.carried_collision)
    return (hit, *diag) if hit else (hit,)


def test_the_planning_model_gives_the_legacy_answers(cell):
    assert cell._planning is not None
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
    pm = cell._planning.model
    boxes = cell._box_geom
    assert set(pm.geom_contype[boxes]) == {PlanningModel.BOX_TYPE}
    assert np.array_equal(pm.geom_margin, m.geom_margin)  # the clearance is undone

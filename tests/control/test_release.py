"""The move home (control/release.py): the last-resort lift that pushes the boxes in its
way."""

from types import SimpleNamespace

import numpy as np

from step_sim.control.free_moves import MAX_RESTING
from step_sim.control.outcome import Outcome
from step_sim.control.release import AfterRelease


class _Mover:
    """Plans a lift only where every box of ``in_way`` is ignored; a wall (``wall``) or an
    IK failure (``ik``) stops every plan."""

    def __init__(self, cell, in_way, wall=False, ik=False):
        self.cell, self.in_way, self.wall, self.ik = cell, tuple(in_way), wall, ik
        self.calls: list[tuple[int, ...]] = []

    def plan(self, wps, q, box=None):
        ignored = () if box is None else tuple(box)
        self.calls.append(ignored)
        left = [b for b in self.in_way if b not in ignored]
        self.cell.collision.last_collision_boxes = tuple(left[:1])
        if self.ik:
            self.last_failure_kind = Outcome.IK_FAILED
            return None
        if left or self.wall:
            self.last_failure_kind = Outcome.COLLISION
            return None
        return [np.zeros((1, 6))]


def _lift(mover_kw, against=()):
    cell = SimpleNamespace(collision=SimpleNamespace(last_collision_boxes=()))
    mover = _Mover(cell, **mover_kw)
    after = AfterRelease(cell, SimpleNamespace(via_step_m=0.05), mover)
    p = np.array([0.9, 0.4, 0.4])
    plan = after._lift_through(p, p + [0.0, 0.0, 0.9], np.eye(3), np.zeros(6), against)
    return plan, mover.calls


def test_the_last_resort_lift_pushes_the_boxes_in_its_way():
    plan, calls = _lift({"in_way": [31, 12]})
    assert plan is not None
    assert calls == [(), (31,), (31, 12)]
    plan, calls = _lift({"in_way": [31]}, against=(4,))
    assert plan is not None and calls == [(4,), (4, 31)]


def test_the_last_resort_lift_stops_at_a_wall_an_ik_failure_or_too_many_boxes():
    assert _lift({"in_way": [31], "wall": True})[0] is None
    plan, calls = _lift({"in_way": [31], "ik": True})
    assert plan is None and calls == [()]
    plan, calls = _lift({"in_way": range(10)})
    assert plan is None and len(calls[-1]) == MAX_RESTING

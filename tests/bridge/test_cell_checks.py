"""The join's checks around an action (bridge/cell_checks.py)."""

import numpy as np
import pytest

from step_sim.bridge.cell_checks import moved_blocks, never_moved
from step_sim.control.measure import MeasuredAction
from step_sim.control.outcome import Outcome
from step_sim.packing.env_types import Placement
from step_sim.packing.items import Item

CELL = 0.08


def _action(outcome, attempts):
    return MeasuredAction(item=0, outcome=outcome, attempts=attempts)


STILL = (np.zeros(3), np.eye(3))


@pytest.mark.parametrize(
    "m, end, expected",
    [
        (_action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]), STILL, True),
        (_action(Outcome.NOT_GRASPABLE, [Outcome.IK_FAILED]), STILL, True),
        (_action(Outcome.NOT_GRASPABLE, [Outcome.NOT_GRASPABLE]), STILL, True),
        # a box that was carried and lost before the plan failed is not re-decided
        (
            _action(Outcome.NOT_GRASPABLE, [Outcome.SUCTION_LOST, Outcome.NOT_GRASPABLE]),
            STILL,
            False,
        ),
        (
            _action(Outcome.COLLISION, [Outcome.COLLISION]),
            (np.array([0.0, 0.08, 0.0]), np.eye(3)),
            False,
        ),
        # let go after a weak-grip check, it dropped back 40 mm off: still on the belt
        (
            _action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]),
            (np.array([0.04, 0.0, 0.0]), np.eye(3)),
            True,
        ),
        (_action(Outcome.SUCTION_LOST, [Outcome.SUCTION_LOST]), STILL, False),
    ],
)
def test_only_untouched_plan_failures_are_re_decided(m, end, expected):
    assert never_moved(m, STILL, end) is expected


class _Bin:
    """A 10x10x10 grid of 80 mm cells with its corner at the world origin."""

    origin, inner, cell_m, grid = np.zeros(3), np.full(3, 0.8), CELL, (10, 10, 10)

    def placement_center(self, position, size):
        return (np.asarray(position, float) + np.asarray(size, float) / 2) * CELL


class _Task:
    bin = _Bin()


class _Cell:
    """One box, 2x2x1 cells (4 mm clearance), at a settable pose."""

    def __init__(self, pos, R):
        self.pose = (np.asarray(pos, float), np.asarray(R, float))

    def box_pose(self, box):
        return self.pose

    def box_half_extents(self, box):
        return np.array([0.078, 0.078, 0.038])


def _rot_x(deg):
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


PLACED = Placement(0, "top", False, (2, 3, 0), (2, 2, 1), 1.0)
PLANNED_CENTRE = np.array([3.0, 4.0, 0.5]) * CELL


@pytest.mark.parametrize(
    "offset, R, expected",
    [
        # settled on its cells (within the 10 mm the executor nudges a target by)
        ((0.006, -0.008, 0.0), np.eye(3), []),
        # pushed 30 mm along +x: it claims the next column, not up to the top
        ((0.030, 0.0, 0.0), np.eye(3), [(0, ((2, 3, 0), (5, 5, 1)))]),
        # tilted 12 deg about x: nothing is stacked on its columns (its edges reach 4 mm
        # past them, within the nudge)
        ((0.0, 0.0, 0.012), _rot_x(12.0), [(0, ((2, 3, 0), (4, 5, 10)))]),
        ((0.0, 0.0, 0.005), _rot_x(3.0), []),
        # pushed off the bin
        ((0.0, 1.0, 0.0), np.eye(3), [(0, None)]),
    ],
)
def test_moved_blocks_hold_where_a_placed_box_really_lies(offset, R, expected):
    cell = _Cell(PLANNED_CENTRE + np.asarray(offset), R)
    by_id = {0: Item(0, (2, 2, 1))}
    got = moved_blocks([PLACED], _Task(), cell, by_id, {0: 0}, (10, 10, 10))
    assert got == expected

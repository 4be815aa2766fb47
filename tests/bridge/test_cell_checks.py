"""The join's checks around an action (bridge/cell_checks.py)."""

import numpy as np
import pytest

from step_sim.bridge.cell_checks import OnBelt, left_on_belt, moved_blocks
from step_sim.control.measure import MeasuredAction
from step_sim.control.outcome import Outcome
from step_sim.packing.env import Placement
from step_sim.packing.items import Item
from step_sim.sim.layout import CellLayout

CELL = 0.08


def _rot_x(deg):
    c, s = np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _action(outcome, attempts):
    return MeasuredAction(item=0, outcome=outcome, attempts=attempts)


class _Conveyor:
    """Slot 0 centred at (-0.8, 0, 0.55) on a 0.5 m belt, 0.46 m slot pitch."""

    layout = CellLayout()

    def slot_pose(self, slot):
        return np.array([-0.8, 0.0, 0.55]), np.pi / 2


class _BeltTask:
    conveyor = _Conveyor()
    staging_top_center = np.array([0.05, -0.95, 0.55])


ON_SLOT = (np.array([-0.8, 0.0, 0.63]), np.eye(3))


def _moved(dx=0.0, dy=0.0, dz=0.0, R=None):
    return ON_SLOT[0] + np.array([dx, dy, dz]), np.eye(3) if R is None else R


@pytest.mark.parametrize(
    "m, end, expected",
    [
        (_action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]), ON_SLOT, OnBelt.UPRIGHT),
        (_action(Outcome.NOT_GRASPABLE, [Outcome.IK_FAILED]), ON_SLOT, OnBelt.UPRIGHT),
        (_action(Outcome.NOT_GRASPABLE, [Outcome.NOT_GRASPABLE]), ON_SLOT, OnBelt.UPRIGHT),
        # a box that was carried and lost before the plan failed is not re-decided
        (
            _action(Outcome.NOT_GRASPABLE, [Outcome.SUCTION_LOST, Outcome.NOT_GRASPABLE]),
            ON_SLOT,
            OnBelt.NO,
        ),
        (_action(Outcome.SUCTION_LOST, [Outcome.SUCTION_LOST]), ON_SLOT, OnBelt.NO),
        # let go after a weak-grip check, it dropped back 100 mm off: still on its slot
        (_action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]), _moved(dx=0.1), OnBelt.UPRIGHT),
        # pushed along the belt past half the slot pitch, or off the belt: not on its slot
        (_action(Outcome.COLLISION, [Outcome.COLLISION]), _moved(dy=0.25), OnBelt.NO),
        (_action(Outcome.NO_SEAL, [Outcome.NO_SEAL]), _moved(dz=-0.6), OnBelt.NO),
        # set down on the staging table by the detour, then too weak a grip there
        (
            _action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]),
            (np.array([0.05, -0.95, 0.63]), np.eye(3)),
            OnBelt.UPRIGHT,
        ),
        # tipped over on the belt: its faces are not the grid's any more
        (_action(Outcome.WEAK_GRIP, [Outcome.WEAK_GRIP]), _moved(R=_rot_x(30.0)), OnBelt.TIPPED),
    ],
)
def test_only_plan_failures_left_on_their_slot_are_re_decided(m, end, expected):
    assert left_on_belt(m, ON_SLOT, end, _BeltTask(), 0) is expected


class _Bin:
    """A 10x10x10 grid of 80 mm cells with its corner at the world origin."""

    origin, inner, cell_m, grid = np.zeros(3), np.full(3, 0.8), CELL, (10, 10, 10)
    grid_origin = origin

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

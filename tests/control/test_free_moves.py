"""The mover's collision checks between checked poses (control/free_moves.py), on a cell
double whose arm touches a wall wherever joint 0 is inside ``wall`` (rad) and joint 1 is
low (above 0.5 rad; the transit posture holds it at 0), and each box of ``boxes`` (index
-> joint-0 interval) there, unless ignored."""

from types import SimpleNamespace

import numpy as np

from step_sim.control.free_moves import (
    FREE_CHECK_RAD,
    MAX_RESTING,
    FreeMoveChecks,
    resting_against,
)


class _Cell:
    def __init__(self, wall=(0.9, 1.1), boxes=None):
        self.wall, self.boxes = wall, dict(boxes or {})
        self.checked: list[np.ndarray] = []
        self.ik = SimpleNamespace(posture=np.zeros(6))
        self.collision = SimpleNamespace(last_collision_boxes=())

    def arm_collides(self, q, box, held=None, clearance=0.0):
        self.checked.append(np.array(q, float))
        if q[1] <= 0.5:
            return False
        ignored = box if isinstance(box, tuple) else (() if box is None else (box,))
        hit = [b for b, (lo, hi) in self.boxes.items() if lo < q[0] < hi and b not in ignored]
        self.collision.last_collision_boxes = tuple(hit[:1])
        return bool(hit) or bool(self.wall[0] < q[0] < self.wall[1])


LOW = np.array([0.0, 1.0, 0, 0, 0, 0])


def test_sweep_finds_a_collision_between_the_vias():
    # a trajectory whose joint 0 runs 0 -> 2 rad in 1 s, held low: only its inside crosses
    # the wall at 0.9..1.1 rad, and the sampled sweep sees it
    traj = SimpleNamespace(
        duration=1.0, sample=lambda t: (np.atleast_1d(t)[:, None] * [2.0, 0, 0, 0, 0, 0] + LOW,)
    )
    assert FreeMoveChecks(_Cell()).sweep_collides(traj, 0, None)
    assert not FreeMoveChecks(_Cell(wall=(5.0, 6.0))).sweep_collides(traj, 0, None)


def test_a_free_move_is_checked_along_its_joint_line():
    cell = _Cell()
    checks = FreeMoveChecks(cell)
    end = LOW + [1.5, 0, 0, 0, 0, 0]
    assert checks.free_move_collides(LOW, end, None, None)
    inside = sorted(float(q[0]) for q in cell.checked if 0 < q[0] < 1.5)
    assert np.diff(inside).max() <= FREE_CHECK_RAD + 1e-9
    # a start that already touches the cell is not held against the move
    start = LOW + [1.0, 0, 0, 0, 0, 0]
    assert not checks.free_move_collides(start, end, None, None)


def test_the_transit_goes_over_the_wall_or_is_refused():
    end = LOW + [1.5, 0, 0, 0, 0, 0]
    vias = FreeMoveChecks(_Cell()).transit(LOW, end, None, None)
    assert np.allclose(vias, [np.zeros(6), [1.5, 0, 0, 0, 0, 0]])  # up, across, down
    high_wall = _Cell()
    high_wall.arm_collides = lambda q, box, held=None, clearance=0.0: bool(0.9 < q[0] < 1.1)
    assert FreeMoveChecks(high_wall).transit(LOW, end, None, None) is None


def test_a_move_from_a_wall_contact_is_checked_once_clear_of_it():
    # the start touches the wall at 0.9..1.1 rad; past it the move crosses a second one
    cell = _Cell()
    cell.arm_collides = lambda q, box, held=None, clearance=0.0: bool(
        q[1] > 0.5 and (0.9 < q[0] < 1.1 or 1.6 < q[0] < 1.7)
    )
    cell.collision = SimpleNamespace(last_collision_boxes=())
    checks = FreeMoveChecks(cell)
    start = LOW + [1.0, 0, 0, 0, 0, 0]
    assert checks.free_move_collides(start, LOW + [2.0, 0, 0, 0, 0, 0], None, None)
    assert not checks.free_move_collides(start, LOW + [1.5, 0, 0, 0, 0, 0], None, None)


def test_a_move_from_a_box_it_rests_on_may_touch_only_that_box_while_it_leaves():
    start, end = LOW + [1.0, 0, 0, 0, 0, 0], LOW + [2.0, 0, 0, 0, 0, 0]
    # resting on box 3 (0.8..1.3 rad), no wall: sliding off it is allowed
    rests = _Cell(wall=(9.0, 9.5), boxes={3: (0.8, 1.3)})
    assert not FreeMoveChecks(rests).free_move_collides(start, end, None, None)
    # box 5 overlaps box 3's end: met while the arm still touches box 3
    beside = _Cell(wall=(9.0, 9.5), boxes={3: (0.8, 1.3), 5: (1.25, 1.4)})
    assert FreeMoveChecks(beside).free_move_collides(start, end, None, None)
    # box 5 further on, met after the arm left box 3
    further = _Cell(wall=(9.0, 9.5), boxes={3: (0.8, 1.3), 5: (1.6, 1.7)})
    assert FreeMoveChecks(further).free_move_collides(start, end, None, None)


class _Touching:
    """The arm touches ``touching`` (and a wall where ``wall``), reported one at a time."""

    def __init__(self, touching, wall=False):
        self.touching, self.wall = tuple(touching), wall
        self.collision = SimpleNamespace(last_collision_boxes=())

    def arm_collides(self, q, box, held=None, clearance=0.0):
        ignored = box if isinstance(box, tuple) else (() if box is None else (box,))
        left = [b for b in self.touching if b not in ignored]
        self.collision.last_collision_boxes = tuple(left[:1])
        return bool(left) or self.wall


def test_every_box_the_arm_touches_is_found():
    assert resting_against(_Touching([7, 3]), None) == (7, 3)
    assert resting_against(_Touching([]), None) is None


def test_a_wall_alone_gives_none_and_a_wall_beside_boxes_stops_the_search():
    assert resting_against(_Touching([], wall=True), None) is None
    assert resting_against(_Touching([5], wall=True), None) == (5,)


def test_the_search_is_bounded():
    assert len(resting_against(_Touching(range(10)), None)) == MAX_RESTING

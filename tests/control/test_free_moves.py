"""The mover's collision checks between checked poses (control/free_moves.py), on a cell
double whose arm touches a wall wherever joint 0 is inside ``wall`` (rad) and joint 1 is
low (above 0.5 rad; the transit posture holds it at 0)."""

from types import SimpleNamespace

import numpy as np

from step_sim.control.free_moves import FREE_CHECK_RAD, FreeMoveChecks


class _Cell:
    def __init__(self, wall=(0.9, 1.1)):
        self.wall = wall
        self.checked: list[np.ndarray] = []
        self.ik = SimpleNamespace(posture=np.zeros(6))

    def arm_collides(self, q, box, held=None, clearance=0.0):
        self.checked.append(np.array(q, float))
        return bool(self.wall[0] < q[0] < self.wall[1] and q[1] > 0.5)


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

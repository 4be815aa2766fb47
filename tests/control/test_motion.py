"""Motion planning (control/motion.py): free joint moves are checked along their path."""

from types import SimpleNamespace

import numpy as np

from step_sim.control.free_moves import FREE_CHECK_RAD
from step_sim.control.motion import Mover
from step_sim.control.outcome import Outcome


class _Cell:
    """An arm whose IK puts joint 0 at the target's x (rad); everything between
    ``wall`` rad is in collision, as is the box ``box`` whenever joint 0 is past 1.9."""

    def __init__(self, wall=(0.9, 1.1)):
        self.wall = wall
        self.checked: list[float] = []
        self.collision = SimpleNamespace(last_collision="")

        def solve(pos, R, *a, **k):
            q = np.zeros(6)
            q[0] = pos[0]
            return SimpleNamespace(q=q, converged=True, pos_err_m=0.0, rot_err_deg=0.0)

        self.ik = SimpleNamespace(
            solve=solve,
            solve_multi=lambda pos, R, seeds: solve(pos, R),
            base_pos=np.zeros(3),
            posture=np.zeros(6),
        )

    def arm_collides(self, q, box, held=None, clearance=0.0):
        self.checked.append(float(q[0]))
        return bool(self.wall[0] < q[0] < self.wall[1]) or (box is None and q[0] > 1.9)


def _pose(x):
    return (np.array([x, 0.0, 0.5]), np.eye(3))


def test_a_free_move_through_an_obstacle_fails_though_both_ends_are_clear():
    cell = _Cell()
    mover = Mover(cell)
    assert mover.plan([[_pose(1.5)]], np.zeros(6), free_first=True) is None
    assert mover.last_failure_kind is Outcome.COLLISION
    assert "free move" in mover.last_failure
    # checked every FREE_CHECK_RAD from the start up to the obstacle
    path = sorted(q for q in cell.checked if q <= 1.1)
    assert path[0] == 0.0 and 0.9 < path[-1] < 1.1
    assert np.diff(path).max() <= FREE_CHECK_RAD + 1e-9
    # the same move clear of the obstacle plans
    assert Mover(_Cell(wall=(5.0, 6.0))).plan([[_pose(1.5)]], np.zeros(6), free_first=True)


def test_the_grasped_box_is_an_obstacle_until_the_press():
    # box 0 stands in the way beyond 1.9 rad: the approach waypoint must not touch it,
    # the press waypoint (touch_from=1) may
    cell = _Cell(wall=(5.0, 6.0))
    mover = Mover(cell)
    assert mover.plan([[_pose(1.5)], [_pose(1.95)]], np.zeros(6), 0, True, touch_from=1)
    assert mover.plan([[_pose(1.95)], [_pose(1.99)]], np.zeros(6), 0, True, touch_from=1) is None


class _LowCell(_Cell):
    """Joint 1 at 1.0 rad holds the arm low; low, everything with joint 0 in ``wall`` is
    in collision (a bin wall the forearm sweeps through), high (joint 1 at the reference
    posture's 0) nothing is."""

    def __init__(self, wall=(0.9, 1.1)):
        super().__init__(wall)

        def solve(pos, R, *a, **k):
            q = np.zeros(6)
            q[0], q[1] = pos[0], 1.0
            return SimpleNamespace(q=q, converged=True, pos_err_m=0.0, rot_err_deg=0.0)

        self.ik.solve = solve
        self.ik.solve_multi = lambda pos, R, seeds: solve(pos, R)

    def arm_collides(self, q, box, held=None, clearance=0.0):
        self.checked.append(float(q[0]))
        return bool(self.wall[0] < q[0] < self.wall[1] and q[1] > 0.5)


def test_a_free_move_through_a_wall_low_down_goes_over_it_at_the_transit_height():
    cell = _LowCell()
    start = np.array([0.0, 1.0, 0, 0, 0, 0])
    plan = Mover(cell).plan([[_pose(1.5)]], start, free_first=True)
    assert plan is not None
    q = np.vstack([start, plan[0]])
    # up (joint 1 to the posture's 0), across at that height, down
    assert np.allclose(q, [start, [0, 0, 0, 0, 0, 0], [1.5, 0, 0, 0, 0, 0], [1.5, 1, 0, 0, 0, 0]])
    # the joint lines between them clear the wall everywhere
    for a, b in zip(q[:-1], q[1:], strict=True):
        line = [a + (b - a) * f for f in np.linspace(0, 1, 200)]
        assert not any(cell.arm_collides(c, None) for c in line)
    # where the raised route is blocked too, the move is refused
    blocked = _LowCell()
    blocked.arm_collides = lambda q, box, held=None, clearance=0.0: bool(0.9 < q[0] < 1.1)
    assert Mover(blocked).plan([[_pose(1.5)]], start, free_first=True) is None

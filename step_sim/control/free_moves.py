"""Collision checks of the arm's moves between checked poses: a timed trajectory sampled in
time, a free joint move along its joint line, and the raised transit route a free move
takes when its direct line touches the cell.

:class:`FreeMoveChecks` is a part of :class:`~step_sim.control.motion.Mover`
(``mover.checks``), given the mover's cell: it asks the
:class:`~step_sim.control.cell.Cell` protocol's ``arm_collides`` and ``ik.posture``, and
holds no state of its own.
"""

from __future__ import annotations

import numpy as np

from step_sim.control.cell import Cell
from step_sim.control.trajectory import JointTrajectory

Pose = tuple[np.ndarray, np.ndarray]
"""A tool or box pose: position (m) and 3x3 rotation matrix, in the world frame or, for
a held box, in the tool frame."""

FREE_CHECK_RAD = 0.05
"""Joint step (rad, largest joint) between the collision checks along a free joint move:
at the IRB 2600's 1.65 m reach 0.05 rad moves the tool at most ~80 mm, below the 80 mm
approach standoff. Checking only a move's end is not enough: such a move can sweep the
cup plate through the box it is about to grasp (seen: a 3.5 kg box pushed 150 mm and
tipped on the staging table, then 'no cup sealed on the face')."""


TRANSIT_JOINTS = [1, 2]
"""Joints (shoulder, elbow) a free move's transit route sets to the reference posture's."""

SWEEP_DT_S = 0.02
"""Sampling step (s) of :meth:`FreeMoveChecks.sweep_collides`: at the fastest level's 2.5 m/s tool
speed bound (control/speed.py) at most 50 mm between checks, under the 80 mm cell."""


MAX_RESTING = 4
"""Most boxes :func:`resting_against` collects."""


def resting_against(cell: Cell, q) -> tuple[int, ...] | None:
    """The boxes the arm at ``q`` touches (each found by ignoring those before it, at
    most :data:`MAX_RESTING`), or None where it touches none (or something else, a wall).
    The arm rests against boxes where a retreat found no path after a release: a free
    move from there may touch them while it leaves (:meth:`FreeMoveChecks._leaves_contact`),
    and the move home's short steps may too (``control.release``)."""
    boxes: tuple[int, ...] = ()
    while len(boxes) < MAX_RESTING and cell.arm_collides(q, boxes or None, None):
        found = [b for b in cell.collision.last_collision_boxes if b not in boxes]
        if not found:
            break
        boxes += (found[0],)
    return boxes or None


def _line(q0, q1) -> list[np.ndarray]:
    """The configurations strictly between q0 and q1 on their joint line, every
    ``FREE_CHECK_RAD`` of the largest joint (the points a free move is checked at)."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    n = int(np.ceil(np.abs(q1 - q0).max() / FREE_CHECK_RAD))
    return [q0 + (q1 - q0) * (k / n) for k in range(1, n)]


class FreeMoveChecks:
    """The mover's sweep, free-move and transit checks on ``cell`` (see module docstring)."""

    def __init__(self, cell: Cell) -> None:
        self.cell = cell

    def sweep_collides(
        self,
        traj: JointTrajectory,
        box: int | None,
        held: Pose | None,
        dt: float = SWEEP_DT_S,
        clearance: float = 0.0,
    ) -> bool:
        """Whether the arm (and ``box`` carried at ``held``) touches the cell anywhere along
        the timed trajectory, sampled every ``dt`` s: the plan checks only its vias.
        ``clearance`` as in ``Cell.arm_collides``, unless the start is inside it already."""
        times = np.arange(dt, traj.duration, dt)
        if times.size == 0:
            return False
        c = self.cell
        clearance = self._clearance_from(traj.sample(0.0)[0], box, held, clearance)
        q_all = traj.sample(times)[0]
        return any(c.arm_collides(q, box, held, clearance) for q in q_all)

    def free_move_collides(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        box: int | None,
        held: Pose | None,
        clearance: float = 0.0,
    ) -> bool:
        """Whether the joint-interpolated move q0 -> q1 touches the cell between its ends
        (``box``: the carried box, with ``held``; ``clearance``: see
        ``Cell.arm_collides``). A start inside the clearance is not held against what
        follows inside it; a start that touches something is checked by
        :meth:`_leaves_contact`."""
        c = self.cell
        n = int(np.ceil(np.abs(np.asarray(q1) - q0).max() / FREE_CHECK_RAD))
        if n < 2:
            return False
        if c.arm_collides(q0, box, held):
            return self._leaves_contact(q0, q1, box, held)
        clearance = self._clearance_from(q0, box, held, clearance)
        return any(c.arm_collides(q, box, held, clearance) for q in _line(q0, q1))

    def _leaves_contact(self, q0, q1, box: int | None, held: Pose | None) -> bool:
        """Whether a free move from a start that touches something (the arm resting against
        a box it let go, left there by a retreat that found no path) touches the cell: the
        move is not refused for where it starts, so until its first point clear of
        everything each point may touch what the start touches (the boxes it rests
        against, :func:`resting_against`; a start against a wall, or carrying a box, may
        touch anything there); from that point on it is checked like any move. Measured:
        with every point after such a start left unchecked, the approach from a plate
        resting on a box just placed on the floor swept the arm through the bin: a placed
        40 x 40 x 32 cm box flew 1.9 m out of it and four others were knocked off their
        cells (whole bin, seed 1, STEP-3 episode 1)."""
        c = self.cell
        ignore = None
        if held is None:
            resting = resting_against(c, q0) or ()
            ignore = (*(() if box is None else (box,)), *resting)
            if c.arm_collides(q0, ignore or None, None):
                ignore = None  # touching a wall or itself too: what is touched is unknown
        leaving = True
        for q in _line(q0, q1):
            if leaving:
                if not c.arm_collides(q, box, held):
                    leaving = False
                elif ignore is not None and c.arm_collides(q, ignore or None, None):
                    return True
            elif c.arm_collides(q, box, held):
                return True
        return False

    def _clearance_from(self, q0, box, held, clearance: float) -> float:
        """``clearance``, or 0 where the move starts inside it already (the arm just let
        go of a box, or stands at a standoff nearer than it): a move is not refused for
        where it starts."""
        if clearance > 0 and self.cell.arm_collides(q0, box, held, clearance):
            return 0.0
        return clearance

    def transit(
        self,
        q0: np.ndarray,
        q1: np.ndarray,
        box: int | None,
        held: Pose | None,
        clearance: float = 0.0,
    ) -> list[np.ndarray] | None:
        """Via configurations of a free move q0 -> q1 routed through the transit height, or
        None if that route touches the cell too.

        The direct joint interpolation from a posture low in the bin to the far side of the
        conveyor swings the forearm through a bin wall (measured: every approach refused,
        the arm stuck after 12 actions). An industrial cell's program then moves through a
        raised posture: shoulder and elbow go to the reference posture's (the ``home``
        keyframe: upper arm up, forearm level, tool 1.67 m above the floor) while the base
        and wrist stay, the base and wrist turn at that height, and the arm comes down to
        q1, each of the three joint lines checked like a direct move. The two raised
        postures are the vias; the executor checks the smooth path through them as timed
        and stops at each where it leaves the lines too far (``Executor``'s approach)."""
        ref = np.asarray(self.cell.ik.posture, float)
        up0, up1 = np.array(q0, float), np.array(q1, float)
        up0[TRANSIT_JOINTS] = ref[TRANSIT_JOINTS]
        up1[TRANSIT_JOINTS] = ref[TRANSIT_JOINTS]
        corners = [np.asarray(q0, float), up0, up1, np.asarray(q1, float)]
        if any(self.cell.arm_collides(q, box, held, clearance) for q in (up0, up1)):
            return None
        for a, b in zip(corners[:-1], corners[1:], strict=True):
            if self.free_move_collides(a, b, box, held, clearance):
                return None
        return [up0, up1]

"""What the executor does after a release: the retreat off the placed box and over the
bin wall, the wait until the released box comes to rest (its displacement and tilt
from the plan are the action's placement error), and the move home when no approach
plans from where the arm stands.

A part of :class:`~step_sim.control.executor.Executor`: :class:`AfterRelease` takes the
cell, the executor's config (:class:`~step_sim.control.executor_config.ExecutorConfig`)
and its mover. Neither step is counted in the action's measured time (docs/design.md,
"Time accounting").
"""

from __future__ import annotations

import numpy as np

from step_sim.control.free_moves import MAX_RESTING, resting_against
from step_sim.control.measure import tilt_angle
from step_sim.control.outcome import Outcome
from step_sim.control.paths import UP, PlaceTarget, line

HOME_SIDESTEPS_M = (
    (0.0, 0.0, 0.0),
    *((dx, dy, 0.0) for d in (0.04, 0.08) for dx, dy in ((d, 0), (-d, 0), (0, d), (0, -d))),
)
"""Horizontal steps (m) tried before :meth:`AfterRelease.go_home`'s lift: straight up
first, then 40 and 80 mm along each bin axis (half and one grid cell); the arm may touch
the first box it rests against (:func:`resting_against`)."""
HOME_SHORT_STEPS_M = tuple(
    (dx, dy, 0.0) for dx, dy in ((0.02, 0), (-0.02, 0), (0, 0.02), (0, -0.02))
)
"""Steps (m) tried where none of :data:`HOME_SIDESTEPS_M` plans, the arm allowed to touch
every box it rests against: between two boxes, a 40 mm step meets the one across.
Measured: after a placement the plate stood 0.41 m high in the bin between two
neighbours, one of them taller; the retreat found no path, every lift and 40 / 80 mm
sidestep met one of them or the wall, and 15 boxes in a row were refused and sent down the
reject lane (whole-bin round 9, top-face-space episode 5); a 20 mm step gets it out. Tried
last, so a move home that planned before plans as it did."""
HOME_LIFT_M = 0.30
"""How far above the bin wall top the tool rises before :meth:`AfterRelease.go_home`'s
joint move (m): clear of the wall tops and of the tallest boxes on the belt."""


class AfterRelease:
    """Retreat and settle (see module docstring)."""

    def __init__(self, cell, cfg, mover) -> None:
        self.cell = cell
        """The cell (``control.cell.Cell``)."""
        self.cfg = cfg
        """The executor's ``ExecutorConfig``."""
        self.mover = mover
        """The executor's ``Mover``."""

    def retreat(self, clear_z: float | None = None) -> None:
        """Back off the face and rise; with ``clear_z`` (bin wall top) the cups end
        ``retreat_clear_m`` above it: the next approach is a free joint move, and one that
        starts below the rim drags the gripper along the wall (the arm stalls there).

        The retreat follows the tool in straight lines from the current configuration
        (the IK stays on its branch, every via pose collision-checked): a free joint move
        here once swung the arm through the boxes just placed (measured: two placed boxes
        pushed 59 and 237 mm off their cells by one retreat). If no such path exists the
        arm rises straight up as far as it can plan, else stays."""
        p, R = self.cell.tool_pose()
        back = p - R[:, 2] * 0.05 + UP * 0.10
        wps = [line(p, back, R, self.cfg.via_step_m)]
        if clear_z is not None and back[2] < clear_z + self.cfg.retreat_clear_m:
            top = back.copy()
            top[2] = clear_z + self.cfg.retreat_clear_m
            wps.append(line(back, top, R, self.cfg.via_step_m))
        q = self.cell.arm_q()
        plan = self.mover.plan(wps, q)
        if plan is None:
            plan = self.mover.plan([line(p, p + UP * 0.15, R, self.cfg.via_step_m)], q)
        if plan is not None:
            self.mover.run(self.mover.trajectory(q, plan, ["retreat"] * len(plan), None))

    def go_home(self, clear_z: float) -> bool:
        """Bring the arm back to its reference posture (the ``home`` keyframe) from where a
        retreat left it: the tool straight up to ``HOME_LIFT_M`` above ``clear_z`` (the bin
        wall top), or first a step sideways (``HOME_SIDESTEPS_M``), then a checked free
        joint move home (or its raised transit route); where none of those plans, the lift
        that pushes the boxes in its way (:meth:`_lift_through`).
        Returns whether the arm moved. Used when no approach plans from where the arm
        stands: left low in the bin against a box by a retreat that found no path, every
        free move and its transit met the cell (measured: one whole-bin episode refused
        28 decisions in a row from one such pose, the tool 0.4 m below the rim). Like the
        retreat, not counted in any action's time."""
        cell = self.cell
        p, R = cell.tool_pose()
        q = cell.arm_q()
        home = np.asarray(cell.ik.posture, float)
        top = p.copy()
        top[2] = max(p[2], clear_z + HOME_LIFT_M)
        # an arm left resting against boxes (a failed retreat) may slide off them going
        # up; one wedged under a neighbour's edge first steps sideways off it
        resting = resting_against(cell, q)
        tries = [(resting[:1] if resting else None, step) for step in HOME_SIDESTEPS_M]
        tries += [(resting, step) for step in HOME_SHORT_STEPS_M]
        plan = [] if top[2] <= p[2] else None
        for against, step in tries if plan is None else ():
            side = p + np.asarray(step, float)
            up = side.copy()
            up[2] = top[2]
            lift = [line(p, side, R, self.cfg.via_step_m)] if np.any(step) else []
            plan = self.mover.plan([*lift, line(side, up, R, self.cfg.via_step_m)], q, against)
            if plan is not None:
                break
        if plan is None:
            plan = self._lift_through(p, top, R, q, resting or ())
        if plan is None:
            return False
        q_top = plan[-1][-1] if plan else q
        checks = self.mover.checks
        if not checks.free_move_collides(q_top, home, None, None):
            joint = [home[None, :]]
        else:
            vias = checks.transit(q_top, home, None, None)
            if vias is None:
                return False
            joint = [np.array([*vias, home])]
        wps = [*plan, *joint]
        self.mover.run(self.mover.trajectory(q, wps, ["home"] * len(wps), None))
        return True

    def _lift_through(self, p, top, R, q, against: tuple[int, ...]):
        """The straight lift to ``top`` planned with the arm allowed to push the boxes in
        its way (each found by the failed plan before, at most :data:`MAX_RESTING`), or
        None where a wall, the arm itself or an IK failure stops it. The last resort of
        :meth:`go_home`: measured, after a placement the tool stood 0.40 m above the bin
        floor near its right wall, beside a box knocked off its cell (whole bin, seed 1, STEP-3
        episode 5); every lift and step met that box or the wall, the arm stayed there,
        and the 25 decisions that followed were refused (3 boxes diverted). Replayed with
        this lift: 2 refusals in the episode, nothing diverted, no other box knocked off.
        The push is physics like any other contact; a box it moves off its cell is
        counted knocked off."""
        wps = [line(p, top, R, self.cfg.via_step_m)]
        while True:
            plan = self.mover.plan(wps, q, against or None)
            if plan is not None or len(against) >= MAX_RESTING:
                return plan
            if self.mover.last_failure_kind is not Outcome.COLLISION:
                return None
            found = [b for b in self.cell.collision.last_collision_boxes if b not in against]
            if not found:
                return None
            against += (found[0],)

    def settle(self, box: int, dest: PlaceTarget) -> tuple[float, float]:
        """Wait for the released box to stop; displacement (mm) and tilt (deg) from plan."""
        dt, t = self.cell.control_dt, 0.0
        while t < self.cfg.settle_max_s:
            self.mover.hold(dt * 5)
            t += dt * 5
            if np.linalg.norm(self.cell.box_velocity(box)) < 0.005:
                break
        p, R = self.cell.box_pose(box)
        return float(np.linalg.norm(p - dest.pos) * 1000), tilt_angle(dest.R, R)

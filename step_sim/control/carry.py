"""Running a planned pick, a part of the executor: the approach and the straight move onto
the face, the loaded carry with the descent corrected for the box as it sits in the cups,
and the speed level the load on the sealed cups allows.

:class:`Carrier` takes the cell, the executor's config, its mover and its
:class:`~step_sim.control.pick_plan.PickPlanner` (for the corrected descent); the
executor's attempts and the staging detour both run their plans with it.
"""

from __future__ import annotations

import numpy as np

from step_sim.control.grip_check import carry_rotations
from step_sim.control.load import Grip, LevelChoice, choose_level
from step_sim.control.measure import relative_pose
from step_sim.control.motion import APPROACH_CLEARANCE_M, MoveOutcome
from step_sim.control.paths import PlaceTarget
from step_sim.control.speed import SpeedLevel


class Carrier:
    """Runs the plans of one cell (see module docstring)."""

    def __init__(self, cell, cfg, mover, planner) -> None:
        self.cell = cell
        """The cell (``control.cell.Cell``)."""
        self.cfg = cfg
        """The executor's ``ExecutorConfig``."""
        self.mover = mover
        """The executor's ``Mover``."""
        self.planner = planner
        """The executor's ``PickPlanner`` (the corrected descent above the target)."""

    def approach_and_grasp(self, first) -> None:
        """Run a pick plan's unloaded part: the approach (its joint waypoints but the last)
        at level 0, then the straight move onto the face at ``cfg.grasp_v_m_s``."""
        cell, mv, cfg = self.cell, self.mover, self.cfg
        if cfg.grasp_v_m_s is None:
            mv.run(
                mv.trajectory(
                    cell.arm_q(), first, ["approach"] * (len(first) - 1) + ["grasp"], None
                )
            )
            return
        if len(first) > 1:
            approach = first[:-1]
            traj = mv.trajectory(cell.arm_q(), approach, ["approach"] * len(approach), None)
            if mv.checks.sweep_collides(traj, None, None, clearance=APPROACH_CLEARANCE_M):
                # the spline through a waypoint's vias bows off the checked joint lines
                # (measured: over a slab's top edge at 0 mm, which pushed it off the
                # staging table): stop at every via instead, on exactly those lines
                approach = [np.asarray(q)[None] for wp in approach for q in np.asarray(wp)]
                traj = mv.trajectory(cell.arm_q(), approach, ["approach"] * len(approach), None)
            mv.run(traj)
        gentle = SpeedLevel(0, cfg.grasp_a_m_s2, cfg.grasp_v_m_s, 1.0)
        mv.run(mv.trajectory(cell.arm_q(), first[-1:], ["grasp"], gentle))

    def carry(self, box: int, rest, labels, dest: PlaceTarget, level, monitor) -> MoveOutcome:
        """Run the loaded plan ``rest`` (its last waypoint the place descent) to above the
        target, re-measure the box in the cups and correct the descent for what it
        shifted on the way (a camera check in a real cell: held boxes creep a few tens
        of mm in the cups over a carry), then go down."""
        cell, mv = self.cell, self.mover
        q0 = cell.arm_q()
        rel0 = relative_pose(*cell.tool_pose(), *cell.box_pose(box))
        traj = mv.trajectory(q0, rest[:-1], labels[:-1], level, self.cfg.blend)
        if self.cfg.blend and mv.checks.sweep_collides(traj, box, rel0):
            # the blended path leaves the checked vias and meets the cell between them:
            # stop at each via instead (joint-straight segments between close vias)
            traj = mv.trajectory(q0, rest[:-1], labels[:-1], level, False)
        res = mv.run(traj, monitor, box)
        if not res.ok:
            return res
        rel = relative_pose(*cell.tool_pose(), *cell.box_pose(box))
        fix = self.planner.corrected_descent(box, dest, rel) or rest[-1:]
        res2 = mv.run(mv.trajectory(cell.arm_q(), fix, ["place"], level), monitor, box)
        res.ok, res.reason, res.label = res2.ok, res2.reason, res2.label
        res.slowed = res.slowed or res2.slowed
        for k, v in res2.by_label.items():
            res.by_label[k] = res.by_label.get(k, 0.0) + v
        return res

    def load_level(self, box: int, rel, tool_wps, level: SpeedLevel) -> LevelChoice | None:
        """The level to carry ``box`` at from the load on the cups that sealed (None: the
        check is off). ``rel`` is the box-in-tool pose, ``tool_wps`` the loaded path."""
        if not self.cfg.load_speed or not hasattr(self.cell, "cup_forces"):
            return None
        cell = self.cell
        force = np.asarray(cell.cup_forces(), float)
        on = force > 0
        grip = Grip(cell.box_mass(box), np.asarray(rel[0]), cell.cup_positions()[on], force[on])
        return choose_level(
            grip, carry_rotations(tool_wps), self.cfg.safety_factor, start=level.index
        )

    def fk_poses(self, joint_wps) -> list:
        """Tool poses at the joint waypoints' ends (for the load check of a staging carry)."""
        return [self.cell.ik.fk(np.asarray(w)[-1]) for w in joint_wps]

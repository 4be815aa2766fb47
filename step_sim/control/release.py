"""What the executor does after a release: the retreat off the placed box and over the
bin wall, and the wait until the released box comes to rest (its displacement and tilt
from the plan are the action's placement error).

A part of :class:`~step_sim.control.executor.Executor`: :class:`AfterRelease` takes the
cell, the executor's config (:class:`~step_sim.control.executor_config.ExecutorConfig`)
and its mover. Neither step is counted in the action's measured time (docs/design.md,
"Time accounting").
"""

from __future__ import annotations

import numpy as np

from step_sim.control.measure import tilt_angle
from step_sim.control.paths import UP, PlaceTarget, line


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

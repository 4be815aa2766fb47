"""What the executor needs from a simulated cell (implemented by adapters).

The executor only talks to this protocol, so the same motion code runs on the full
``sim.PackingTask`` (see :mod:`step_sim.control.task_cell`) and on small test scenes.
All poses are world-frame (position m, 3x3 rotation matrix); velocities m/s.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from step_sim.control.ik import IKSolver


class CollisionDiagnostics(Protocol):
    """What the last :meth:`Cell.arm_collides` check found (for failure reasons and the
    blocked-target rule; ``control.arm_collision.ArmCollision`` in the physics cell)."""

    last_collision: str
    """The geom pair of the last hit."""
    last_collision_boxes: tuple[int, ...]
    """Boxes (indices) among the geoms of the last carried-box hit."""
    carried_collision: bool
    """The last check's hit was the carried box's (not the arm's or gripper's)."""


class Cell(Protocol):
    """Control-rate access to a physics cell with one arm and a suction gripper."""

    control_dt: float
    """Seconds of simulated time per :meth:`step`."""
    ik: IKSolver
    """IK of the suction site, with this cell's arm base pose."""
    on_step: Callable[[], None] | None
    """Called after every control step (video capture); may be None."""
    collision: CollisionDiagnostics
    """What the last :meth:`arm_collides` check found."""

    @property
    def time(self) -> float:
        """Simulated time (s)."""
        ...

    def arm_q(self) -> np.ndarray:
        """Measured arm joint positions (rad)."""
        ...

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> None:
        """Command the servos to ``q_ref`` (and velocity feed-forward ``qd_ref``, default
        zero) and advance one control step."""
        ...

    def set_vacuum(self, on: bool) -> None:
        """Vacuum command of all cups."""
        ...

    def cup_contacts(self, box: int) -> int:
        """Number of cups touching ``box``."""
        ...

    def cup_forces(self) -> np.ndarray:
        """(n_cups,) holding force (N) each cup's vacuum achieves now (0: leaking)."""
        ...

    def cup_positions(self) -> np.ndarray:
        """(n_cups, 2) cup centres in the suction-site frame (m)."""
        ...

    def box_mass(self, box: int) -> float:
        """Mass of ``box`` (kg)."""
        ...

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        """Suction-site pose."""
        ...

    def tool_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Suction-site linear and angular velocity (world frame)."""
        ...

    def box_pose(self, box: int) -> tuple[np.ndarray, np.ndarray]:
        """Centre pose of ``box``."""
        ...

    def box_velocity(self, box: int) -> np.ndarray:
        """Centre linear velocity of ``box``."""
        ...

    def box_spin(self, box: int) -> np.ndarray:
        """Angular velocity of ``box`` (rad/s, world axes)."""
        ...

    def seal_efficiency(self, box: int, face: str) -> float:
        """Share of the ideal cup force a seal on ``face`` of ``box`` achieves."""
        ...

    def box_half_extents(self, box: int) -> np.ndarray:
        """Half sizes of ``box`` along its own x, y, z (m)."""
        ...

    def arm_collides(
        self, q: np.ndarray, box: int | None, held=None, clearance: float = 0.0
    ) -> bool:
        """Whether the arm at ``q`` would touch anything but ``box`` (kinematic check);
        with ``held`` (box-in-tool position, rotation) the box is carried and checked too;
        ``clearance`` (m): nearer than this to a box counts as touching it."""
        ...

    def staging_pose(self) -> tuple[np.ndarray, float]:
        """Centre of the staging table's top surface and its yaw (rad)."""
        ...

"""Whether the arm at a joint configuration touches the cell: the planning check of
:class:`~step_sim.control.physics_cell.PhysicsCell`, with a carried box moved along and an
optional clearance.

A mixin of ``PhysicsCell``: it reads the cell's model and data, its scratch data, the
arm's qpos addresses, the boxes' geoms and free-joint addresses and the robot's bodies and
geoms, and runs on the scratch data only (the physics state is never touched).
"""

from __future__ import annotations

import mujoco
import numpy as np

from step_sim.sim.reach_map import geom_label

CARRIED_PENETRATION_M = 0.01
"""Overlap (m) of a carried box with the cell that counts as a collision in planning. A
box set down flush against a neighbour, or a wall, overlaps by the few mm that placed
boxes are off their cells; sweeping through a neighbour overlaps by far more."""


class ArmCollision:
    """``arm_collides`` and the last collision it found (see module docstring)."""

    def arm_collides(
        self, q: np.ndarray, box: int | None, held=None, clearance: float = 0.0
    ) -> bool:
        """Whether the arm at ``q`` touches the cell. ``box`` is the box being grasped:
        its contacts are ignored, unless ``held`` (its pose in the tool frame, position
        and rotation) says it is carried: then it is moved with the tool and checked
        against everything but the gripper (a carried box must clear belt neighbours,
        walls and placed boxes as the arm does). ``clearance`` (m): the arm must also stay
        that far from every box it does not ignore (boxes are pushed by a graze that the
        2 mm contact tolerance lets through)."""
        s = self._scratch
        s.qpos[:] = self.d.qpos
        s.qpos[self._qadr] = q
        mujoco.mj_kinematics(self.m, s)
        ignore = self._box_geom[box] if box is not None else -1
        carried = -1
        if held is not None and box is not None:
            p_t = s.site_xpos[self._site]
            R_t = s.site_xmat[self._site].reshape(3, 3)
            adr = self._box_qadr[box]
            s.qpos[adr : adr + 3] = p_t + R_t @ np.asarray(held[0], float)
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, (R_t @ np.asarray(held[1], float).reshape(3, 3)).ravel())
            s.qpos[adr + 3 : adr + 7] = quat
            mujoco.mj_kinematics(self.m, s)
            carried, ignore = ignore, -1
        widened = self._robot_geoms
        if clearance > 0:
            # contacts are generated up to a geom's margin: widened on the robot's geoms
            # for this check only (the boxes' would add every pair of neighbours in the
            # bin; the model is the physics' own, restored before it steps again)
            margins = self.m.geom_margin[widened].copy()
            self.m.geom_margin[widened] = clearance
        try:
            mujoco.mj_collision(self.m, s)
        finally:
            if clearance > 0:
                self.m.geom_margin[widened] = margins
        self.carried_collision = False
        """The last collision found was the carried box's (not the arm's or gripper's)."""
        for i in range(s.ncon):
            c = s.contact[i]
            near = clearance > 0 and (
                c.geom1 in self._box_geom_set or c.geom2 in self._box_geom_set
            )
            if (c.dist > -0.002 and not near) or ignore in (c.geom1, c.geom2):
                continue
            b1, b2 = self.m.geom_bodyid[c.geom1], self.m.geom_bodyid[c.geom2]
            r1, r2 = b1 in self._robot_bodies, b2 in self._robot_bodies
            if carried in (c.geom1, c.geom2):
                if r1 or r2 or c.dist > -CARRIED_PENETRATION_M:
                    continue  # the cups and plate hold it; flush neighbours are fine
                self.last_collision = (
                    f"carried box: {geom_label(self.m, c.geom1)} / {geom_label(self.m, c.geom2)}"
                )
                self.last_collision_boxes = tuple(
                    self._box_geom.index(g) for g in (c.geom1, c.geom2) if g in self._box_geom
                )
                self.carried_collision = True
                return True
            if r1 != r2:
                self.last_collision = (
                    f"{geom_label(self.m, c.geom1)} / {geom_label(self.m, c.geom2)}"
                )
                return True
        return False

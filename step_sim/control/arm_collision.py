"""Whether the arm at a joint configuration touches the cell: the planning check that
:class:`~step_sim.control.physics_cell.PhysicsCell` owns (``cell.collision``) and answers
``Cell.arm_collides`` with, a carried box moved along and an optional clearance.

:class:`ArmCollision` is given the compiled model and the physics data (read, never
written: the check runs on its own scratch data), the arm's qpos addresses, the tool site,
the boxes' geoms and the robot's bodies; it keeps the diagnostics of its last check.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import mujoco
import numpy as np

from step_sim.sim.reach_map import geom_label

CARRIED_PENETRATION_M = 0.01
"""Overlap (m) of a carried box with the cell that counts as a collision in planning. A
box set down flush against a neighbour, or a wall, overlaps by the few mm that placed
boxes are off their cells; sweeping through a neighbour overlaps by far more."""


class ArmCollision:
    """The arm's planning collision check and the last collision it found (see module
    docstring).

    Two implementations give the same answers: the legacy one collides the whole model on
    the scratch data and walks every contact in Python; with ``planning_model``
    (``CellPaths.planning_model``) the collision runs on a :class:`PlanningModel`, a
    collision-only copy of the model in which boxes do not collide with each other (those
    pairs can never be a hit), and only the contacts that can be one are looked at."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        arm_qpos: np.ndarray,
        tool_site: int,
        box_geoms: Sequence[int],
        robot_bodies: Iterable[int],
        planning_model: bool = False,
    ) -> None:
        """``arm_qpos``: the arm joints' qpos addresses; ``tool_site``: the suction site's
        id; ``box_geoms``: each box's collision geom (box index = position); ``robot_bodies``:
        the arm's moving links and the gripper (a contact between one of them and anything
        else is a hit)."""
        self.m, self.d = model, data
        self._qadr = np.asarray(arm_qpos, int)
        self._site = int(tool_site)
        self._box_geom = [int(g) for g in box_geoms]
        self._box_geom_set = frozenset(self._box_geom)
        m = model
        self._box_qadr = [
            int(m.jnt_qposadr[m.body_jntadr[m.geom_bodyid[g]]]) for g in self._box_geom
        ]
        self._robot_bodies = set(robot_bodies)
        # the robot's collision geoms: the clearance check widens their margin
        self._robot_geoms = np.array(
            [
                g
                for g in range(m.ngeom)
                if m.geom_bodyid[g] in self._robot_bodies
                and (m.geom_contype[g] or m.geom_conaffinity[g])
            ],
            int,
        )
        self._scratch = mujoco.MjData(m)
        self.planning: PlanningModel | None = (
            PlanningModel(m, self._box_geom, self._robot_geoms, self._robot_bodies)
            if planning_model
            else None
        )
        """The collision-only copy the check runs on (None: the legacy whole-model check)."""
        self.last_collision = ""
        """The geom pair of the last :meth:`collides` hit (diagnostics)."""
        self.last_collision_boxes: tuple[int, ...] = ()
        """Boxes (indices) among the geoms of the last hit (diagnostics; the executor's
        move home lets the arm leave a box it rests against)."""
        self.carried_collision = False
        """The last check's hit was the carried box's (not the arm's or gripper's)."""

    def collides(
        self, q: np.ndarray, box: int | tuple[int, ...] | None, held=None, clearance: float = 0.0
    ) -> bool:
        """Whether the arm at ``q`` touches the cell. ``box`` is the box being grasped:
        its contacts are ignored (a tuple: the boxes the arm rests against, all ignored;
        never with ``held``), unless ``held`` (its pose in the tool frame, position
        and rotation) says it is carried: then it is moved with the tool and checked
        against everything but the gripper (a carried box must clear belt neighbours,
        walls and placed boxes as the arm does). ``clearance`` (m): the arm must also stay
        that far from every box it does not ignore (boxes are pushed by a graze that the
        2 mm contact tolerance lets through)."""
        plan = self.planning
        m = self.m if plan is None else plan.model
        s = self._scratch if plan is None else plan.data
        s.qpos[:] = self.d.qpos
        s.qpos[self._qadr] = q
        mujoco.mj_kinematics(m, s)
        # the box geoms whose contacts are ignored (none, the grasped box, or the boxes the
        # arm rests against)
        if isinstance(box, tuple):
            ignore, box = tuple(self._box_geom[b] for b in box), None
        else:
            ignore = () if box is None else (self._box_geom[box],)
        carried = -1
        if held is not None and box is not None:
            p_t = s.site_xpos[self._site]
            R_t = s.site_xmat[self._site].reshape(3, 3)
            adr = self._box_qadr[box]
            s.qpos[adr : adr + 3] = p_t + R_t @ np.asarray(held[0], float)
            quat = np.zeros(4)
            mujoco.mju_mat2Quat(quat, (R_t @ np.asarray(held[1], float).reshape(3, 3)).ravel())
            s.qpos[adr + 3 : adr + 7] = quat
            mujoco.mj_kinematics(m, s)
            carried, ignore = ignore[0], ()
        self.carried_collision = False
        if plan is not None:
            plan.collide(s, carried, clearance)
            return self._scan_contacts(s, ignore, carried, clearance)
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
        for i in range(s.ncon):
            c = s.contact[i]
            if self._is_hit(c.geom1, c.geom2, c.dist, ignore, carried, clearance):
                return True
        return False

    def _scan_contacts(self, s, ignore: tuple[int, ...], carried: int, clearance: float) -> bool:
        """The contact loop of :meth:`collides` over the planning data's contacts:
        the same rule, in the same contact order, on the contacts that can be a hit
        (one geom on the robot, or the carried box), selected as arrays first."""
        n = s.ncon
        if n == 0:
            return False
        con = s.contact
        g1, g2 = con.geom1[:n], con.geom2[:n]
        robot = self.planning.robot_body_of_geom
        cand = (robot[g1] != robot[g2]) | (g1 == carried) | (g2 == carried)
        for i in np.flatnonzero(cand).tolist():
            if self._is_hit(int(g1[i]), int(g2[i]), float(con.dist[i]), ignore, carried, clearance):
                return True
        return False

    def _is_hit(
        self, g1: int, g2: int, dist: float, ignore: tuple[int, ...], carried: int, clearance
    ):
        """Whether one contact (geoms, distance) of a planning check is a collision, and
        if so its diagnostics (``last_collision``, ``last_collision_boxes``,
        ``carried_collision``)."""
        near = clearance > 0 and (g1 in self._box_geom_set or g2 in self._box_geom_set)
        if (dist > -0.002 and not near) or g1 in ignore or g2 in ignore:
            return False
        b1, b2 = self.m.geom_bodyid[g1], self.m.geom_bodyid[g2]
        r1, r2 = b1 in self._robot_bodies, b2 in self._robot_bodies
        if carried in (g1, g2):
            if r1 or r2 or dist > -CARRIED_PENETRATION_M:
                return False  # the cups and plate hold it; flush neighbours are fine
            self.last_collision = (
                f"carried box: {geom_label(self.m, g1)} / {geom_label(self.m, g2)}"
            )
            self.last_collision_boxes = tuple(
                self._box_geom.index(g) for g in (g1, g2) if g in self._box_geom
            )
            self.carried_collision = True
            return True
        if r1 != r2:
            self.last_collision = f"{geom_label(self.m, g1)} / {geom_label(self.m, g2)}"
            self.last_collision_boxes = tuple(
                self._box_geom.index(g) for g in (g1, g2) if g in self._box_geom
            )
            return True
        return False


class PlanningModel:
    """A collision-only copy of the cell's model for planning checks.

    The copy differs from the physics model only in its collision filter bits and in the
    robot geoms' margins, which a check with a clearance widens here instead of on the
    physics' own model. Boxes move their contype / conaffinity onto two bits no other
    geom uses, and every other geom gains the matching bit exactly where it collided with
    boxes before: box-other pairs collide as before, other-other pairs are untouched, and
    box-box pairs (never a planning hit: neither geom is the robot's) are not generated.
    A carried box is given both bits for its check, so it meets the other boxes again.
    The copy never steps; its data is the planning scratch.
    """

    BOX_TYPE, BOX_AFFINITY = 1 << 30, 1 << 29
    """The two filter bits of boxes in the copy (MuJoCo's masks are 32-bit ints)."""

    def __init__(self, m, box_geoms, robot_geoms, robot_bodies) -> None:
        import copy

        self.model = copy.copy(m)
        self.data = mujoco.MjData(self.model)
        pm = self.model
        boxes = np.asarray(box_geoms, int)
        ct, ca = m.geom_contype[boxes], m.geom_conaffinity[boxes]
        if len(set(ct.tolist())) > 1 or len(set(ca.tolist())) > 1:
            from step_sim.errors import ConfigError

            raise ConfigError("the planning model needs every box geom on the same filter bits")
        ct_b, ca_b = (int(ct[0]), int(ca[0])) if boxes.size else (0, 0)
        if (ct_b | ca_b) & (self.BOX_TYPE | self.BOX_AFFINITY) or np.any(
            (m.geom_contype | m.geom_conaffinity) & (self.BOX_TYPE | self.BOX_AFFINITY)
        ):
            from step_sim.errors import ConfigError

            raise ConfigError("the cell model already uses the planning model's filter bits")
        others = np.setdiff1d(np.arange(m.ngeom), boxes)
        meets_box_type = (ct_b & m.geom_conaffinity[others]) != 0
        meets_box_aff = (m.geom_contype[others] & ca_b) != 0
        pm.geom_conaffinity[others[meets_box_type]] |= self.BOX_TYPE
        pm.geom_contype[others[meets_box_aff]] |= self.BOX_AFFINITY
        pm.geom_contype[boxes] = self.BOX_TYPE
        pm.geom_conaffinity[boxes] = self.BOX_AFFINITY
        self._robot_geoms = np.asarray(robot_geoms, int)
        self._margins = m.geom_margin[self._robot_geoms].copy()
        self.robot_body_of_geom = np.isin(m.geom_bodyid, list(robot_bodies))
        """Per geom: on a robot body (the arm's links and the gripper)."""

    def collide(self, s, carried: int, clearance: float) -> None:
        """``mj_collision`` on the copy for one check: the carried box (-1: none) meets
        the other boxes, the robot geoms' margins are ``clearance`` where it is > 0."""
        pm = self.model
        if clearance > 0:
            pm.geom_margin[self._robot_geoms] = clearance
        if carried >= 0:
            pm.geom_contype[carried] = self.BOX_TYPE | self.BOX_AFFINITY
            pm.geom_conaffinity[carried] = self.BOX_TYPE | self.BOX_AFFINITY
        try:
            mujoco.mj_collision(pm, s)
        finally:
            if clearance > 0:
                pm.geom_margin[self._robot_geoms] = self._margins
            if carried >= 0:
                pm.geom_contype[carried] = self.BOX_TYPE
                pm.geom_conaffinity[carried] = self.BOX_AFFINITY

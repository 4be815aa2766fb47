"""The regrasp detour through the staging table, a part of the executor.

A face that cannot be grasped where the box stands (IK fails, a joint limit, the arm would
hit the conveyor) is reached by picking the box by the face that points up now, setting it
down on the staging table turned about the vertical so that the wanted face becomes
reachable, and picking it again. Of the turns, the first is taken whose follow-up pick
plans, so the detour is only made when it leads somewhere. :class:`Staging` takes the
cell, the executor's config and mover, and its planner, carrier and retreat
(:class:`~step_sim.control.executor.Executor` composes them).
"""

from __future__ import annotations

import numpy as np

from step_sim.control.grasp import FACE_NORMALS, rot_z
from step_sim.control.measure import GraspMonitor, relative_pose
from step_sim.control.outcome import Attempt, Outcome
from step_sim.control.paths import UP, PlaceTarget
from step_sim.control.pick_plan import PickPlan
from step_sim.control.speed import SpeedLevel

TURNS = (0.0, np.pi, np.pi / 2, -np.pi / 2)
"""Turns about the vertical the staging set-down tries."""


LEVEL_DEG = 3.0
"""A box whose up face is tilted more than this (deg) is set down on the staging table
level (up face up): one re-picked from where it settled tilted in the bin. Boxes on the
belt stand upright within a fraction of a degree and are set down as they are held."""


def levelled(R_b, up_face: str) -> np.ndarray:
    """The rotation of a box at ``R_b`` turned, by the least rotation, so that its face
    ``up_face`` points straight up; ``R_b`` itself within ``LEVEL_DEG``."""
    R_b = np.asarray(R_b, float)
    n = R_b @ FACE_NORMALS[up_face]
    angle = float(np.arccos(np.clip(n @ UP, -1.0, 1.0)))
    if np.degrees(angle) <= LEVEL_DEG:
        return R_b
    axis = np.cross(n, UP)
    axis /= max(float(np.linalg.norm(axis)), 1e-12)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    turn = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    return turn @ R_b


def presenting_turns(R_b, face: str, staging_pos, base_pos) -> list[float]:
    """``TURNS`` ordered by how squarely each presents ``face`` to the robot base (its
    horizontal normal toward the base first): the most reachable set-down is tried first."""
    to_base = np.asarray(base_pos, float)[:2] - np.asarray(staging_pos, float)[:2]
    to_base /= max(float(np.linalg.norm(to_base)), 1e-9)
    normal = np.asarray(R_b) @ FACE_NORMALS[face]
    return sorted(TURNS, key=lambda t: -float((rot_z(t) @ normal)[:2] @ to_base))


class Staging:
    """The staging detour of one cell (see module docstring)."""

    def __init__(self, cell, cfg, mover, planner, carrier, after) -> None:
        self.cell = cell
        """The cell (``control.cell.Cell``)."""
        self.cfg = cfg
        """The executor's ``ExecutorConfig``."""
        self.mover = mover
        """The executor's ``Mover``."""
        self.planner = planner
        """The executor's ``PickPlanner`` (both picks of the detour, its failure reason)."""
        self.carrier = carrier
        """The executor's ``Carrier`` (runs the pick to the table)."""
        self.after = after
        """The executor's ``AfterRelease`` (the retreat off the set-down box)."""

    def stage(self, box: int, face: str, level: SpeedLevel, final: PlaceTarget) -> Attempt | None:
        """Move the box to the staging table so ``face`` becomes graspable; None = done."""
        planner = self.planner
        planner.plan_failure = ""
        staged = self.plan(box, face, final)
        if staged is None:
            why = f" (staging: {planner.plan_failure})" if planner.plan_failure else ""
            return Attempt.failed(
                Outcome.NOT_GRASPABLE,
                f"face {face} not graspable here and no staging turn makes it graspable{why}",
                fatal=True,
            )
        plan, dest = staged
        res = self.run(box, plan, level)
        if not res.ok:
            return res
        self.after.retreat()
        self.mover.hold(0.3)
        return None

    def plan(self, box: int, face: str, final: PlaceTarget):
        """(pick plan to the staging table, its target) or None.

        The box is picked by the face that points up now and set down turned about the
        vertical (level, :func:`levelled`, where it was picked tilted); of the turns, the
        first is taken whose follow-up pick of ``face`` (to ``final``) plans, so the detour
        is only made when it leads somewhere.
        """
        planner = self.planner
        # the set-down's transit clears the bin walls too: from the conveyor the base
        # swings over the bin to reach the table (joint 1 stays within +-180 deg)
        for up_face, dest in self._set_downs(box, face, final.clear_z):
            after = planner.plan(box, face, final, self.cell.ik.posture, pose=(dest.pos, dest.R))
            if after is None:
                continue
            # not the 180 deg twin: it would turn the face just checked away again
            plan = planner.plan(box, up_face, dest, self.cell.arm_q(), twin=False)
            if plan is None:
                continue
            return plan, dest
        return None

    def can_stage(self, box: int, face: str, clear_z: float) -> bool:
        """Whether the detour could make ``face`` graspable, whatever the target: for some
        set-down of :meth:`plan`, the face is graspable on the table
        (:meth:`PickPlanner.can_grasp` from the posture) and the pick by the face that
        points up now plans onto the table (transit above ``clear_z``, the bin rim)."""
        cell, planner = self.cell, self.planner
        for up_face, dest in self._set_downs(box, face, clear_z):
            if not planner.can_grasp(box, face, cell.ik.posture, pose=(dest.pos, dest.R)):
                continue
            if planner.plan(box, up_face, dest, cell.arm_q(), twin=False) is not None:
                return True
        return False

    def _set_downs(self, box: int, face: str, clear_z: float):
        """(the face that points up now, a set-down target on the table) for each turn of
        :func:`presenting_turns`, most reachable first; the transit clears ``clear_z``."""
        cell = self.cell
        p_s, _ = cell.staging_pose()
        R_b = cell.box_pose(box)[1]
        up_face = max(FACE_NORMALS, key=lambda f: (R_b @ FACE_NORMALS[f]) @ UP)
        R_set = levelled(R_b, up_face)
        for turn in presenting_turns(R_set, face, p_s, cell.ik.base_pos):
            R_new = rot_z(turn) @ R_set
            z_c = p_s[2] + float(np.abs(R_new[2]) @ self.planner.he) + 0.002
            pos = np.array([p_s[0], p_s[1], z_c])
            yield up_face, PlaceTarget(pos, R_new, max(p_s[2], clear_z))

    def run(self, box: int, plan: PickPlan, level: SpeedLevel) -> Attempt:
        """Execute an already checked pick plan (the pick to the staging table)."""
        cell, mv, carrier = self.cell, self.mover, self.carrier
        first, rest, labels, dest = plan.first, plan.rest, plan.labels, plan.dest
        carrier.approach_and_grasp(first)
        cell.set_vacuum(True)
        mv.hold(self.cfg.vacuum_s)
        if cell.cup_contacts(box) == 0:
            cell.set_vacuum(False)
            return Attempt.failed(Outcome.NO_SEAL, "no cup sealed while staging")
        rel = relative_pose(*cell.tool_pose(), *cell.box_pose(box))
        choice = carrier.load_level(box, rel, [[(p, R)] for p, R in carrier.fk_poses(rest)], level)
        level = choice.level if choice is not None else level
        monitor = GraspMonitor()
        monitor.start(*cell.tool_pose(), *cell.box_pose(box))
        res = carrier.carry(box, rest, labels, dest, level, monitor)
        cell.set_vacuum(False)
        mv.hold(self.cfg.release_s if res.ok else 0.8)
        if res.ok:
            return Attempt(Outcome.PLACED, f"{res.reason} while staging")
        return Attempt.failed(Outcome.SUCTION_LOST, f"{res.reason} while staging")

"""Pick planning, a part of the executor: grasp candidates ranked by the load check, the
approach planned once per candidate, the loaded path to the target or its twin.

A candidate whose cups cannot hold the box at the slowest level (``MIN_CARRY_FACTOR``) is
not tried (:attr:`~step_sim.control.outcome.Outcome.WEAK_GRIP` when none is left); a
carry whose box meets the cell at the place ends the search (the target is blocked, no
grasp changes that). :class:`PickPlanner` takes the cell, the executor's config and its
mover, and keeps why its last plan failed.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from step_sim.control.cups import grasp_candidates
from step_sim.control.grasp import FACE_NORMALS, grasp_pose, rot_z
from step_sim.control.grip_check import (
    BOTTOM_A_TOOL,
    candidate_grip,
    carriable,
    carry_rotations,
    held_to,
    place_rotations,
)
from step_sim.control.lift_clearance import lift_clear_z
from step_sim.control.load import MIN_CARRY_FACTOR, first_level
from step_sim.control.measure import relative_pose
from step_sim.control.outcome import Outcome
from step_sim.control.paths import UP, PlaceTarget, line, loaded_path, place_descent, yaw_twin

APPROACH_CLEAR_M = 0.25
"""Height (m) above the box top of the via pose of the fallback approach: the cup plate's
half diagonal (0.125 m) twice, so the wrist can turn the plate over the box."""


NUDGE_M = (0.005, 0.010)
"""Horizontal offsets (m) of the fallback targets, where the exact target cannot be
reached (the corrected descent) or is blocked by a neighbour a few mm into its cell (the
pick plan): under the 50 mm on-target bound and the 12 mm a box may sit off its cell
before it blocks the next."""
NUDGES = [np.zeros(3)] + [
    r * np.array([np.cos(a), np.sin(a), 0.0]) for r in NUDGE_M for a in np.arange(8) * np.pi / 4
]


@dataclass(frozen=True)
class PickPlan:
    """A checked joint plan of one pick: the unloaded part, then the loaded part."""

    first: list
    """Joint waypoints of the approach and the straight move onto the face."""
    rest: list
    """Joint waypoints of the loaded part (lift, reorient, transport; the place last)."""
    labels: list
    """The segment label of each of ``rest`` (``reorient`` is timed)."""
    grasp_R: np.ndarray
    """Tool rotation at the grasp."""
    dest: PlaceTarget
    """The target the plan reaches (``dest`` or its 180 deg twin, maybe nudged)."""


class PickPlanner:
    """Plans the picks of one cell (see module docstring)."""

    def __init__(self, cell, cfg, mover) -> None:
        self.cell = cell
        """The cell (``control.cell.Cell``)."""
        self.cfg = cfg
        """The executor's ``ExecutorConfig``."""
        self.mover = mover
        """The executor's ``Mover`` (plans and collision checks)."""
        self.box = 0
        """The box the plans are for (set by :meth:`plan`)."""
        self.he = np.zeros(3)
        """Half extents of the box the action moves (set by :meth:`start`)."""
        self.radius = 1.0
        """The reorientation radius of the last plan found."""
        self.carry_floor = BOTTOM_A_TOOL
        """Slowest tool acceleration (m/s^2) a grasp candidate must hold the box at: the
        ladder's bottom rung, or the creep floor for an action the grid was offered only
        at a creep (``Executor.execute``'s ``creep``; ``grip_check.CellGripFilter``)."""
        self.plan_failure = ""
        """Why the last pick plan failed: stage (grasp / carry) and the mover's reason."""
        self.plan_failure_kind: Outcome | None = None
        """The outcome the last pick plan's failure stands for (None: nothing tried)."""
        self.blocked = False
        """The last attempt's target is blocked: the carried box would overlap the cell
        where it is to be set down."""
        self.free_move_blocked = False
        """Whether some grasp's approach in the last plan failed on its free move from the
        arm's pose (the executor then tries from home, ``AfterRelease.go_home``)."""
        self.grasp_planned = False
        """Whether some candidate's approach and grasp planned in the last plan: where that
        plan failed, it failed on the loaded part, the carry to the target (or its twin)."""

    def start(self, box: int) -> None:
        """Plan for the action that moves ``box``."""
        self.he = self.cell.box_half_extents(box)

    def reset_failure(self) -> None:
        """Forget why the last plan failed (a new attempt begins)."""
        self.plan_failure = ""
        self.plan_failure_kind = None
        self.blocked = False
        self.free_move_blocked = False
        self.grasp_planned = False

    def plan(
        self, box: int, face: str, dest: PlaceTarget, q0: np.ndarray, pose=None, twin=True
    ) -> PickPlan | None:
        """Joint plan (approach, grasp, lift, reorient, transport, place) or None, to
        ``dest`` or else its twin turned 180 deg about the vertical (same footprint; the
        arm may reach one and not the other, e.g. the forearm clears a bin wall).
        Returns a :class:`PickPlan` or None.

        Grasp candidates are tried in :meth:`grasp_variants` order; each one's approach
        is planned once and then carried to either target. ``pose`` (position, rotation)
        plans for the box at a predicted pose instead of where it is now (used to choose
        how to set it down on the staging table). ``twin`` False: ``dest`` only (a staging
        set-down, where the twin would turn the wanted face away from the robot).
        """
        self.box = box
        dests = (dest, replace(dest, R=rot_z(np.pi) @ dest.R)) if twin else (dest,)
        frame = self._grasp_frame(box, face, pose)
        if frame is None:
            return None
        p_b, R_b, he, n_world = frame
        for flip, across, shift, grip in self.grasp_variants(face, p_b, R_b, he):
            pre, press, g_R = self._grasp_poses(face, p_b, R_b, he, flip, across, shift)
            # predicted box in tool once grasped (the measured one replaces it later)
            rel = relative_pose(press, g_R, p_b, R_b)
            held = self._targets_held(grip, p_b, R_b, rel, dests, face)
            if not held:
                continue
            first = self._approach_and_grasp(box, q0, pre, press, g_R, n_world, frame)
            if first is None:
                self.free_move_blocked |= self.mover.free_move_hit
                self.plan_failure = f"grasp: {self.mover.last_failure}"
                self.plan_failure_kind = self.mover.last_failure_kind
                continue
            self.grasp_planned = True
            for d in held:
                for radius in self.cfg.reorient_radii:
                    loaded = self.loaded_poses(p_b, R_b, rel, d, face, radius)
                    rest = self.mover.plan(loaded[0], first[-1][-1], box, held=rel)
                    if rest is not None:
                        self.radius = radius
                        return PickPlan(first, rest, loaded[1], g_R, d)
                    self.plan_failure = f"carry: {self.mover.last_failure}"
                    self.plan_failure_kind = self.mover.last_failure_kind
                    if self._target_blocked(loaded[0]):
                        # the box itself meets the cell where it is to be set down: no
                        # grasp, twin or radius changes that (the twin has its footprint),
                        # a target nudged off a neighbour that sits a few mm into this
                        # cell may (a box placed 17 mm off blocked every target beside
                        # it: 62 boxes diverted in one episode)
                        why = self.mover.last_failure
                        nudged = self._nudged_carry(p_b, R_b, rel, d, face, radius, first, g_R)
                        if nudged is not None:
                            return nudged
                        self.plan_failure = f"place: target blocked ({why})"
                        self.plan_failure_kind = Outcome.COLLISION
                        self.blocked = True
                        return None
                    if face == "top":
                        break
        return None

    def can_grasp(self, box: int, face: str, q0: np.ndarray, pose=None) -> bool:
        """Whether some grasp candidate of ``face`` whose grip holds the box through the
        turn to one of the place orientations the grid may choose for the face
        (``grip_check.place_rotations``) has an approach and a grasp that plan from
        ``q0``, the box where it is (or at ``pose``, (position, rotation)): the part of
        :meth:`plan` that does not depend on the target (``slot_reach`` asks it before
        the grid decides)."""
        self.box = box
        frame = self._grasp_frame(box, face, pose)
        if frame is None:
            return False
        p_b, R_b, he, n_world = frame
        places = place_rotations(face)
        for flip, across, shift, grip in self.grasp_variants(face, p_b, R_b, he):
            if grip is not None and not any(
                held_to([grip], R_b, R, self.carry_floor)
                or held_to([grip], R_b, twin, self.carry_floor)
                for R, twin in places
            ):
                continue
            pre, press, g_R = self._grasp_poses(face, p_b, R_b, he, flip, across, shift)
            if self._approach_and_grasp(box, q0, pre, press, g_R, n_world, frame) is not None:
                return True
        return False

    def _grasp_frame(self, box: int, face: str, pose=None):
        """(box position, rotation, half extents, face normal in the world) for a grasp of
        ``face`` with the box where it is (or at ``pose``); None where the face lies on the
        support (not graspable from there)."""
        p_b, R_b = self.cell.box_pose(box) if pose is None else pose
        n_world = R_b @ FACE_NORMALS[face]
        if n_world @ UP < -0.5:
            return None
        return p_b, R_b, self.cell.box_half_extents(box), n_world

    def _grasp_poses(self, face: str, p_b, R_b, he, flip, across, shift):
        """(pre-grasp position, press position, tool rotation) of one grasp candidate."""
        g_p, g_R = grasp_pose(face, p_b, R_b, he, yaw_flip=flip, across=across, shift=shift)
        z = g_R[:, 2]
        return g_p - z * self.cfg.standoff_m, g_p + z * self.cfg.press_m, g_R

    def _approach_and_grasp(self, box: int, q0, pre, press, g_R, n_world, frame):
        """Joint plan of the approach (:meth:`_approaches`: the next only where the one
        before meets the cell) and the straight press onto the face, or None (the mover's
        ``last_failure`` says why)."""
        p_b, R_b, he, _ = frame
        grasp = [line(pre, press, g_R, self.cfg.via_step_m / 2)]
        first = None
        for approach in self._approaches(pre, g_R, n_world, p_b, he, R_b):
            first = self.mover.plan(approach + grasp, q0, box, free_first=True, touch_from=1)
            if first is not None or self.mover.last_failure_kind is not Outcome.COLLISION:
                break
        return first

    def _approaches(self, pre, g_R, n_world, p_b, he, R_b):
        """Approach waypoints to try, each ending at the pre-grasp pose ``pre``: straight
        in (a side face from 150 mm above its standoff), then, where that free joint move
        sweeps the plate through the cell (often the box itself, when the wrist turns
        over it), from a via pose ``APPROACH_CLEAR_M`` above the box top, where the wrist
        turns clear of it, then straight down to the standoff."""
        side = abs(n_world @ UP) < 0.5
        yield [[(pre + UP * 0.15, g_R), (pre, g_R)] if side else [(pre, g_R)]]
        top = float(p_b[2] + np.abs(R_b[2]) @ he)
        high = pre.copy()
        high[2] = max(pre[2] + 0.15, top + APPROACH_CLEAR_M)
        yield [[(high, g_R), *line(high, pre, g_R, self.cfg.via_step_m)]]

    def replan_loaded(self, box: int, p_b, R_b, rel, dest: PlaceTarget, face: str):
        """(tool waypoints and labels, joint plan or None) of the loaded part for the box
        where it sits in the cups: at the reorientation radius the pick planned, then
        at the others (a few mm of shift can turn a reorientation into a branch jump)."""
        radii = [self.radius] + [r for r in self.cfg.reorient_radii if r != self.radius]
        loaded = None
        for radius in radii if face != "top" else radii[:1]:
            loaded = self.loaded_poses(p_b, R_b, rel, dest, face, radius)
            rest = self.mover.plan(loaded[0], self.cell.arm_q(), box, held=rel)
            if rest is not None:
                return loaded, rest
        return loaded, None

    def carry_clear(self, joint_wps, box: int, rel) -> bool:
        """Whether the carried box at ``rel`` clears the cell at every via of a plan."""
        return all(
            not self.cell.arm_collides(q, box, rel) for wp in joint_wps for q in np.asarray(wp)
        )

    def corrected_descent(self, box: int, dest: PlaceTarget, rel):
        """Joint plan of the descent for the box as it sits in the cups now, onto ``dest``
        or, where the gripper would meet the cell there (the box crept in the cups, and the
        plate now reaches past it toward a wall or a neighbour), onto the nearest target
        nudged by up to ``NUDGE_M`` horizontally; None if none plans."""
        here = self.cell.box_pose(box)[0]
        for nudge in NUDGES:
            target = replace(dest, pos=dest.pos + nudge)
            plan = self.mover.plan(
                [place_descent(here, target, rel, self.cfg)], self.cell.arm_q(), box, held=rel
            )
            if plan is not None:
                return plan
        return None

    def _nudged_carry(self, p_b, R_b, rel, dest: PlaceTarget, face: str, radius, first, g_R):
        """The pick plan to ``dest`` nudged by up to ``NUDGE_M`` horizontally (nearest
        first) where the carried box clears the cell, or None."""
        for nudge in NUDGES[1:]:
            d = replace(dest, pos=dest.pos + nudge)
            loaded = self.loaded_poses(p_b, R_b, rel, d, face, radius)
            rest = self.mover.plan(loaded[0], first[-1][-1], self.box, held=rel)
            if rest is not None:
                self.radius = radius
                return PickPlan(first, rest, loaded[1], g_R, d)
        return None

    def _target_blocked(self, loaded_wps) -> bool:
        """The last carry plan failed because the carried box overlaps the cell at the
        place (the final descent): a box left off its cell, or a wall."""
        return (
            self.cell.collision.carried_collision
            and self.mover.last_failure_kind is Outcome.COLLISION
            and self.mover.failed_waypoint == len(loaded_wps) - 1
        )

    def _targets_held(self, grip, p_b, R_b, rel, dests, face: str) -> list[PlaceTarget]:
        """The targets of ``dests`` the candidate's predicted grip (``grip``: a ``Grip`` and
        its orientations; None when the load check is off) holds the box to at the slowest
        level, along the predicted loaded path's tool orientations
        (:func:`~step_sim.control.grip_check.carry_rotations`, the ones the carrier's check
        reads once the cups have sealed; the turn, not the reorientation radius, sets them).
        Decided before the cups touch the box: where none is held the candidate is not
        tried (``Outcome.WEAK_GRIP``)."""
        if grip is None:
            return list(dests)
        radius = self.cfg.reorient_radii[0]
        held = [
            d
            for d in dests
            if carriable(
                grip[0],
                carry_rotations(self.loaded_poses(p_b, R_b, rel, d, face, radius)[0]),
                self.carry_floor,
            )
        ]
        if not held and self.plan_failure_kind is None:
            # a candidate that held and failed for another reason (IK, a collision) says
            # more about the face; and only a face no candidate holds is refused outright
            self.plan_failure = (
                f"carry: the cups on face {face} do not hold the {self._mass():.1f} kg box "
                f"along the turn to the target at the slowest level with safety factor "
                f"{MIN_CARRY_FACTOR}"
            )
            self.plan_failure_kind = Outcome.WEAK_GRIP
        return held

    def grasp_variants(self, face: str, p_b, R_b, he):
        """(yaw_flip, across, shift, predicted grip) to try: the candidates of
        control/cups.py (without
        ``shift_grasps`` only the shifts that put more cups on the face than a centred
        grasp), ordered by the speed level the load check predicts for them (with the
        cups on the face at full seal, the box mass, held at the grasp and tool down),
        then most cups, smallest shift and the highest safety factor: of two plate turns
        on a side face, the one that peels less is tried first."""
        cands = grasp_candidates(face, R_b, he)
        best = max((c.cups for c in cands if c.shift == (0.0, 0.0)), default=0)
        keep = [c for c in cands if self.cfg.shift_grasps or c.shift == (0.0, 0.0) or c.cups > best]
        scored = []
        weak = 0
        for rank, c in enumerate(keep):
            level, spare, grip = self._predicted_level(face, p_b, R_b, he, c)
            if level is None:
                weak += 1
                continue
            scored.append(
                (level, -c.cups, abs(c.shift[0]) + abs(c.shift[1]), -spare, rank, c, grip)
            )
        if weak and not scored:
            self.plan_failure = (
                f"grasp: no cup placement holds the {self._mass():.1f} kg box by face {face} "
                f"at the slowest level with safety factor {MIN_CARRY_FACTOR}"
            )
            self.plan_failure_kind = Outcome.WEAK_GRIP
        for *_, c, grip in sorted(scored, key=lambda t: t[:5]):
            yield c.yaw_flip, c.across, c.shift, grip

    def _mass(self) -> float:
        return self.cell.box_mass(self.box) if hasattr(self.cell, "box_mass") else 0.0

    def _predicted_level(self, face, p_b, R_b, he, cand) -> tuple[int | None, float, tuple | None]:
        """(level index, spare force N, predicted grip) the load check predicts for a
        grasp candidate, with the cups on the face at the seal the face's surface gives;
        level None: the grip does not meet ``MIN_CARRY_FACTOR`` at the slowest level at
        the grasp or tool down (:mod:`step_sim.control.grip_check`); grip None: the check
        is off."""
        if not self.cfg.load_speed or not hasattr(self.cell, "box_mass"):
            return 0, 0.0, None
        eff = (
            self.cell.seal_efficiency(self.box, face)
            if hasattr(self.cell, "seal_efficiency")
            else 1.0
        )
        g = candidate_grip(face, p_b, R_b, he, cand, self.cell.box_mass(self.box), eff)
        if g is None or not carriable(*g, self.carry_floor):
            return None, 0.0, g
        level, spare = first_level(*g, self.cfg.safety_factor)
        return level, spare, g

    def loaded_poses(
        self, p_b, R_b, rel, dest: PlaceTarget, face: str, reorient_radius: float = 1.0
    ):
        """Tool waypoints of the loaded part: lift, [reorient], transport, place."""
        wps, labels, _ = loaded_path(
            self.cfg, self.cell.ik.base_pos, self.he, p_b, R_b, rel, dest, face,
            reorient_radius, lift_clear_z(self.cell, self.cfg, self.box, p_b, dest),
        )  # fmt: skip
        return wps, labels

    def twin(self, box: int, dest: PlaceTarget) -> PlaceTarget:
        """Of ``dest`` and its 180 deg twin about the vertical, the one that needs less yaw
        beyond the base swing for the box as it stands now (``paths.yaw_twin``)."""
        return yaw_twin(self.cell.ik.base_pos, *self.cell.box_pose(box), dest)

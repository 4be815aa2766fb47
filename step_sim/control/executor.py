"""Execute one packing action (item, face, rotation, bin pose) with the arm in physics.

Sequence per attempt: approach (unloaded, fastest level) -> pre-grasp standoff along the
face normal -> grasp (straight in, vacuum on) -> lift -> reorient (side faces: the wrist
turns the box about its centre until the grasped face is on top) -> transport (rise above
the bin walls and placed boxes, cross, stop above the target) -> place (descend) ->
release -> retreat. Loaded segments run at the attempt's speed level.

A face that cannot be grasped where the box stands (IK fails, a joint limit, or the arm
would hit the conveyor) is re-grasped through the staging table: the box is picked by a
face that works, set down turned so the wanted face is reachable, and picked again; the
time is measured and added to ``reorient_s``. A suction loss (GraspMonitor) switches the
vacuum off, lets the box come to rest where physics puts it, and re-picks it from there
at the next slower speed level, up to ``retry_limit`` failures.

Time accounting (docs/design.md): ``total_s`` approach start -> release; ``transport_s`` grasp
established -> release of the successful attempt; ``reorient_s`` = the timed wrist
reorientation segment (+ the staging detour); ``retry_s`` first failed attempt's start ->
the successful attempt's start. The retreat and the settle wait are not counted.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from step_sim.control.carry import Carrier
from step_sim.control.cell import Cell
from step_sim.control.executor_config import ExecutorConfig
from step_sim.control.grip_check import BOTTOM_A_TOOL
from step_sim.control.load import (
    MIN_CARRY_FACTOR,
    LevelChoice,
)
from step_sim.control.measure import GraspMonitor, MeasuredAction, relative_pose, tilt_angle
from step_sim.control.motion import Mover
from step_sim.control.outcome import Attempt, Outcome
from step_sim.control.paths import (
    PlaceTarget,
    target_rotation,
)
from step_sim.control.pick_plan import PickPlanner
from step_sim.control.release import AfterRelease
from step_sim.control.speed import CREEP_A_TOOL, SPEED_LADDER, SpeedLevel, slower
from step_sim.control.staging import Staging

__all__ = ["Executor", "ExecutorConfig", "PlaceTarget", "target_rotation"]


RECOVER_REACH_M = 0.45
"""A box released tipped or off target is re-picked only this close (m, horizontally) to
its target and below the rim: in the bin, beside the space it was planned for."""
RECOVER_STILL_MM = 10.0
"""A failed re-pick that moved the box less than this (mm) left it where it had settled."""


@dataclass(frozen=True)
class Settled:
    """Where a box released tipped or off target settled, before its re-pick."""

    outcome: Outcome
    """The release's outcome (tipped or off target)."""
    reason: str
    """Its reason."""
    pos: np.ndarray
    """The box centre where it settled (world, m)."""
    made: int
    """Re-picks made so far, this one included (``ExecutorConfig.recover_limit``)."""


@dataclass(frozen=True)
class Grasped:
    """A box held in the cups, checked, before its carry (``Executor._grasp``)."""

    t_grasp: float
    """Cell time the grip was established."""
    tool: tuple
    """Tool pose (position, rotation) at the grasp."""
    box: tuple
    """Box pose (position, rotation) at the grasp."""
    loaded: tuple
    """(tool waypoints, segment labels) of the carry re-planned for the box in the cups."""
    rest: list
    """Joint plan of the carry."""
    choice: LevelChoice | None
    """The load check's level for the sealed cups (None: the check is off)."""


class Executor:
    """Runs actions on a cell; one instance per cell. Composed of parts that each take
    what they use: the mover, the pick planner, the carrier that runs plans, the staging
    detour and what follows a release."""

    def __init__(self, cell: Cell, config: ExecutorConfig | None = None):
        self.cell = cell
        self.cfg = config or ExecutorConfig()
        self.mover = Mover(cell)
        self.planner = PickPlanner(cell, self.cfg, self.mover)
        self.carrier = Carrier(cell, self.cfg, self.mover, self.planner)
        self.after = AfterRelease(cell, self.cfg, self.mover)
        self.staging = Staging(cell, self.cfg, self.mover, self.planner, self.carrier, self.after)
        self.failures: list[str] = []
        """Reasons of the last action's failed attempts (diagnostics)."""
        self.target_failed = False
        """Whether the last attempt's direct plan (from where the box stands) found an
        approach and a grasp but no carry to the target or its twin: the target, not the
        face, is what the cell could not do (the closed loop then moves the item's target
        rather than mask its face)."""

    @property
    def plan_failure(self) -> str:
        """Why the last pick plan failed (``PickPlanner.plan_failure``)."""
        return self.planner.plan_failure

    @property
    def blocked(self) -> bool:
        """The last attempt's target is blocked (``PickPlanner.blocked``)."""
        return self.planner.blocked

    # --------------------------------------------------------------- execution
    def execute(
        self,
        box: int,
        item: int,
        face: str,
        dest: PlaceTarget,
        start_level: int = 0,
        creep: bool = False,
    ) -> MeasuredAction:
        """Pick ``box`` by ``face`` and place it at ``dest``; never raises for a lost box.
        Attempts retry one speed level slower after a failure, up to ``retry_limit``.
        ``creep``: the grid was offered the item only at a creep (no face of it carried at
        ladder speed, ``grip_check.CellGripFilter.allowed``), so the planner keeps grasp
        candidates that hold the box at the creep floor (``speed.CREEP_A_TOOL``)."""
        cell = self.cell
        self.planner.start(box)
        self.planner.carry_floor = CREEP_A_TOOL if creep else BOTTOM_A_TOOL
        dest = self.planner.twin(box, dest)
        self.failures = []
        out = MeasuredAction(item=item)
        t_start = cell.time
        level: SpeedLevel | None = SPEED_LADDER[start_level]
        first_fail: float | None = None
        settled: Settled | None = None
        while True:
            t_attempt = cell.time
            res = self._attempt(box, face, dest, level)
            if res.ok:
                out.retry_s = 0.0 if first_fail is None else t_attempt - first_fail
                self._placed(out, res, box, dest, t_start)
                if not self._recoverable(out, box, dest, settled):
                    return out
                # released tipped or off target in the bin: pick it again from there
                made = 1 if settled is None else settled.made + 1
                settled = Settled(out.outcome, out.reason, cell.box_pose(box)[0], made)
                res = Attempt.failed(out.outcome, f"re-pick: {out.reason}")
                out.outcome, out.reason, out.released = Outcome.PLACED, "", None
            self.failures.append(res.reason)
            out.attempts.append(res.outcome)
            out.retries += 1
            if first_fail is None:
                first_fail = t_attempt
            level = res.level_used or level
            nxt = slower(level) if level is not None else None
            if res.fatal or out.retries > self.cfg.retry_limit:
                self._failed(out, res.reason, box, dest, t_start, first_fail)
                return self._unrecovered(out, box, settled)
            level = nxt or level

    def _recoverable(self, out: MeasuredAction, box: int, dest, settled) -> bool:
        """Whether a box released tipped or off target is picked again: it lies in the bin
        near its target (below the rim, within ``RECOVER_REACH_M``), fewer than
        ``cfg.recover_limit`` re-picks were made and an attempt is left."""
        if out.outcome not in (Outcome.TIPPED, Outcome.OFF_TARGET):
            return False
        made = 0 if settled is None else settled.made
        if made >= self.cfg.recover_limit or out.retries >= self.cfg.retry_limit:
            return False
        p = self.cell.box_pose(box)[0]
        near = float(np.linalg.norm(p[:2] - dest.pos[:2])) <= RECOVER_REACH_M
        return near and float(p[2]) < dest.clear_z

    def _unrecovered(self, out: MeasuredAction, box: int, settled) -> MeasuredAction:
        """A failed re-pick that left the box where it had settled reports the release's
        outcome (the box is in the bin, released, as before the re-pick was tried)."""
        if settled is None:
            return out
        moved = float(np.linalg.norm(self.cell.box_pose(box)[0] - settled.pos))
        if moved * 1000 <= RECOVER_STILL_MM:
            out.outcome, out.released = settled.outcome, True
            out.reason = f"{settled.reason} (re-pick failed: {out.reason})"
        return out

    def _placed(self, out: MeasuredAction, res: Attempt, box: int, dest, t_start: float):
        """The action of a released box: its timings, then how it settled."""
        out.transport_s = res.transport_s
        out.reorient_s = res.reorient_s
        out.level = res.level
        out.safety_factor = res.safety_factor
        out.a_tool = res.a_tool
        out.slowed = bool(res.slowed)
        out.total_s = res.t_release - t_start
        if self.cfg.retreat:
            self.after.retreat(dest.clear_z)
        settle_mm, tilt = self.after.settle(box, dest)
        out.settle_mm, out.tilt_deg = settle_mm, tilt
        out.released = True
        if tilt > self.cfg.tipped_deg:
            out.outcome, out.reason = Outcome.TIPPED, f"tipped {tilt:.0f} deg"
        elif settle_mm > self.cfg.fallen_mm:
            out.outcome = Outcome.OFF_TARGET
            out.reason = f"off target by {settle_mm:.0f} mm"
        return out

    def _failed(self, out: MeasuredAction, reason: str, box: int, dest, t_start, first_fail):
        """The action whose last attempt failed: its last outcome, and where the box is."""
        cell = self.cell
        out.total_s = cell.time - t_start
        out.retry_s = cell.time - (first_fail or t_start)
        out.outcome, out.reason, out.released = out.attempts[-1], reason, False
        if self.failures[0] != reason:  # e.g. a drop that left the box out of reach
            out.note(f"(first failure: {self.failures[0]})")
        p, R = cell.box_pose(box)
        out.settle_mm = float(np.linalg.norm(p - dest.pos) * 1000)
        out.tilt_deg = tilt_angle(dest.R, R)
        if self.cfg.retreat:
            self.after.retreat(dest.clear_z)
        return out

    def _attempt(self, box: int, face: str, dest: PlaceTarget, level: SpeedLevel) -> Attempt:
        """One attempt: plan the pick (through the staging table where the face cannot be
        grasped where the box stands), then run it."""
        planned = self._plan(box, face, dest, level)
        if isinstance(planned, Attempt):
            return planned  # no plan, or a failure while staging
        plan, staging_s = planned
        return self._run(box, face, plan, level, staging_s)

    def _plan(self, box: int, face: str, dest: PlaceTarget, level: SpeedLevel):
        """(the attempt's ``PickPlan``, seconds of the staging detour it needed), or an
        :class:`Attempt` where it fails."""
        cell, planner = self.cell, self.planner
        planner.reset_failure()
        plan = planner.plan(box, face, dest, cell.arm_q())
        if plan is None and planner.free_move_blocked and self.cfg.retreat:
            # the arm may stand where no free move leaves (beside a flush wall): from
            # home, the approach is the one the calibration measured
            if self.after.go_home(dest.clear_z):
                planner.reset_failure()
                plan = planner.plan(box, face, dest, cell.arm_q())
        self.target_failed = plan is None and (planner.grasp_planned or planner.blocked)
        if plan is not None:
            return plan, 0.0
        if planner.blocked:
            return Attempt.failed(Outcome.COLLISION, planner.plan_failure, fatal=True)
        if planner.plan_failure_kind is Outcome.WEAK_GRIP:
            # turning the box on the staging table does not make the face hold it
            return Attempt.failed(Outcome.WEAK_GRIP, planner.plan_failure, fatal=True)
        why, why_kind = planner.plan_failure, planner.plan_failure_kind
        t0 = cell.time
        staged = self.staging.stage(box, face, level, dest)
        if staged is not None:
            if staged.fatal and why:
                staged = replace(
                    staged,
                    reason=f"{staged.reason} (direct plan: {why})",
                    outcome=why_kind or staged.outcome,
                )
            return staged  # a failure while staging
        staging_s = cell.time - t0
        plan = planner.plan(box, face, dest, cell.arm_q())
        if plan is None:
            # the follow-up pick planned for the pose the detour predicted; the box sits
            # where it settled: the next attempt plans again from there, directly or
            # through another turn (the box is on the table, not lost)
            return Attempt.failed(
                planner.plan_failure_kind or Outcome.NOT_GRASPABLE,
                f"face {face} not graspable, even after staging ({planner.plan_failure})",
            )
        return plan, staging_s

    def _run(self, box: int, face: str, plan, level: SpeedLevel, staging_s: float) -> Attempt:
        """Grasp and check the grip (:meth:`_grasp`), carry, release."""
        cell, mv = self.cell, self.mover
        grasped = self._grasp(box, face, plan, level)
        if isinstance(grasped, Attempt):
            return grasped  # no seal, no path from the grasp, or a grip too weak
        choice = grasped.choice
        level = choice.level if choice is not None else level
        monitor = GraspMonitor()
        monitor.start(*grasped.tool, *grasped.box)
        res = self.carrier.carry(box, grasped.rest, grasped.loaded[1], plan.dest, level, monitor)
        cell.set_vacuum(False)
        if not res.ok:
            mv.hold(0.8)  # the box comes to rest where physics puts it
            where = f" in the {res.label}" if res.label else ""
            return Attempt.failed(
                Outcome.SUCTION_LOST,
                f"{res.reason}{where} at level {level.index}",
                level_used=level,
            )
        mv.hold(self.cfg.release_s)
        t_rel = cell.time
        return Attempt(
            Outcome.PLACED,
            t_release=t_rel,
            transport_s=t_rel - grasped.t_grasp,
            reorient_s=res.by_label.get("reorient", 0.0) + staging_s,
            level=level.index,
            safety_factor=choice.factor if choice is not None else 0.0,
            a_tool=level.a_tool,
            slowed=res.slowed,
        )

    def _grasp(self, box: int, face: str, plan, level: SpeedLevel):
        """Approach, seal, and check what sealed: a :class:`Grasped`, or the failed
        :class:`Attempt` (vacuum off again) where no cup sealed, no path leaves the grasp,
        or the cups that sealed reach less than ``MIN_CARRY_FACTOR`` at the slowest level."""
        cell, cfg, carrier = self.cell, self.cfg, self.carrier
        carrier.approach_and_grasp(plan.first)
        cell.set_vacuum(True)
        self.mover.hold(cfg.vacuum_s)
        if cell.cup_contacts(box) == 0:
            cell.set_vacuum(False)
            return Attempt.failed(Outcome.NO_SEAL, "no cup sealed on the face")
        t_grasp, tool, pose = cell.time, cell.tool_pose(), cell.box_pose(box)
        rel = relative_pose(*tool, *pose)
        loaded, rest = self._loaded_plan(box, face, plan, *pose, rel)
        if rest is None:
            cell.set_vacuum(False)
            return Attempt.failed(Outcome.NO_PATH, "no path from the grasp to the bin", fatal=True)
        choice = carrier.load_level(box, rel, loaded[0], level)
        if choice is not None and choice.factor < MIN_CARRY_FACTOR:
            cell.set_vacuum(False)
            return Attempt.failed(
                Outcome.WEAK_GRIP,
                f"the cups that sealed reach safety factor {choice.factor:.2f} "
                f"at the slowest level (< {MIN_CARRY_FACTOR}): not lifted",
                fatal=True,
            )
        return Grasped(t_grasp, tool, pose, loaded, rest, choice)

    def _loaded_plan(self, box: int, face: str, plan, p_b, R_b, rel):
        """(tool waypoints and labels, joint plan or None) of the carry, re-planned with
        the box-in-tool transform physics actually gives, else the predicted plan where
        the box clears the cell along it (the descent is corrected above the target)."""
        loaded, rest = self.planner.replan_loaded(box, p_b, R_b, rel, plan.dest, face)
        if rest is None and self.planner.carry_clear(plan.rest, box, rel):
            fk = [[(p, R)] for p, R in self.carrier.fk_poses(plan.rest)]
            loaded, rest = (fk, plan.labels), plan.rest
        return loaded, rest

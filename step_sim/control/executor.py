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

from dataclasses import replace

import numpy as np

from step_sim.control.cell import Cell
from step_sim.control.executor_config import ExecutorConfig
from step_sim.control.load import (
    MIN_CARRY_FACTOR,
    Grip,
    LevelChoice,
    choose_level,
)
from step_sim.control.measure import GraspMonitor, MeasuredAction, relative_pose, tilt_angle
from step_sim.control.motion import APPROACH_CLEARANCE_M, MoveOutcome, Mover
from step_sim.control.outcome import Attempt, Outcome
from step_sim.control.paths import (
    PlaceTarget,
    target_rotation,
)
from step_sim.control.pick_plan import PickPlanner
from step_sim.control.release import AfterRelease
from step_sim.control.speed import SPEED_LADDER, SpeedLevel, slower
from step_sim.control.staging import StagingMixin

__all__ = ["Executor", "ExecutorConfig", "PlaceTarget", "target_rotation"]


class Executor(PickPlanner, StagingMixin, AfterRelease):
    """Runs actions on a cell; one instance per cell."""

    def __init__(self, cell: Cell, config: ExecutorConfig | None = None):
        self.cell = cell
        self.cfg = config or ExecutorConfig()
        self.mover = Mover(cell)
        self.plan_failure = ""
        """Why the last pick plan failed: stage (grasp / carry) and the mover's reason."""
        self.plan_failure_kind: Outcome | None = None
        """The outcome the last pick plan's failure stands for (None: nothing tried)."""
        self.blocked = False
        """The last attempt's target is blocked: the carried box would overlap the cell
        where it is to be set down."""

    # --------------------------------------------------------------- execution
    def execute(
        self, box: int, item: int, face: str, dest: PlaceTarget, start_level: int = 0
    ) -> MeasuredAction:
        """Pick ``box`` by ``face`` and place it at ``dest``; never raises for a lost box."""
        cell = self.cell
        self._he = cell.box_half_extents(box)
        dest = self._twin(box, dest)
        self.failures: list[str] = []
        """Reasons of this action's failed attempts (diagnostics)."""
        out = MeasuredAction(item=item)
        t_start = cell.time
        level: SpeedLevel | None = SPEED_LADDER[start_level]
        first_fail: float | None = None
        reason = ""
        while True:
            t_attempt = cell.time
            res = self._attempt(box, face, dest, level)
            if res.ok:
                out.retries = 0 if first_fail is None else out.retries
                out.retry_s = 0.0 if first_fail is None else t_attempt - first_fail
                out.transport_s = res.transport_s
                out.reorient_s = res.reorient_s
                out.level = res.level
                out.safety_factor = res.safety_factor
                out.slowed = bool(res.slowed)
                out.total_s = res.t_release - t_start
                if self.cfg.retreat:
                    self._retreat(dest.clear_z)
                settle_mm, tilt = self._settle(box, dest)
                out.settle_mm, out.tilt_deg = settle_mm, tilt
                out.released = True
                if tilt > self.cfg.tipped_deg:
                    out.outcome, out.reason = Outcome.TIPPED, f"tipped {tilt:.0f} deg"
                elif settle_mm > self.cfg.fallen_mm:
                    out.outcome = Outcome.OFF_TARGET
                    out.reason = f"off target by {settle_mm:.0f} mm"
                return out
            reason = res.reason
            self.failures.append(reason)
            out.attempts.append(res.outcome)
            out.retries += 1
            if first_fail is None:
                first_fail = t_attempt
            level = res.level_used or level
            nxt = slower(level) if level is not None else None
            if res.fatal or out.retries > self.cfg.retry_limit:
                break
            level = nxt or level
        out.total_s = cell.time - t_start
        out.retry_s = cell.time - (first_fail or t_start)
        out.outcome, out.reason, out.released = out.attempts[-1], reason, False
        if self.failures[0] != reason:  # e.g. a drop that left the box out of reach
            out.note(f"(first failure: {self.failures[0]})")
        p, R = cell.box_pose(box)
        out.settle_mm = float(np.linalg.norm(p - dest.pos) * 1000)
        out.tilt_deg = tilt_angle(dest.R, R)
        if self.cfg.retreat:
            self._retreat(dest.clear_z)
        return out

    def _attempt(self, box: int, face: str, dest: PlaceTarget, level: SpeedLevel) -> Attempt:
        cell, cfg, mv = self.cell, self.cfg, self.mover
        staging_s = 0.0
        q0 = cell.arm_q()
        self.plan_failure = ""
        self.plan_failure_kind = None
        self.blocked = False
        plan = self._pick_plan(box, face, dest, q0)
        if plan is None and self.blocked:
            return Attempt.failed(Outcome.COLLISION, self.plan_failure, fatal=True)
        if plan is None and self.plan_failure_kind is Outcome.WEAK_GRIP:
            # turning the box on the staging table does not make the face hold it
            return Attempt.failed(Outcome.WEAK_GRIP, self.plan_failure, fatal=True)
        if plan is None:
            why, why_kind = self.plan_failure, self.plan_failure_kind
            t0 = cell.time
            staged = self._stage(box, face, level, dest)
            if staged is not None:
                if staged.fatal and why:
                    staged = replace(
                        staged,
                        reason=f"{staged.reason} (direct plan: {why})",
                        outcome=why_kind or staged.outcome,
                    )
                return staged  # a failure while staging
            staging_s = cell.time - t0
            plan = self._pick_plan(box, face, dest, cell.arm_q())
            if plan is None:
                # the follow-up pick planned for the pose the detour predicted; the box
                # sits where it settled: the next attempt plans again from there,
                # directly or through another turn (the box is on the table, not lost)
                return Attempt.failed(
                    self.plan_failure_kind or Outcome.NOT_GRASPABLE,
                    f"face {face} not graspable, even after staging ({self.plan_failure})",
                )
        first, rest_pred, labels_pred, dest = plan.first, plan.rest, plan.labels, plan.dest
        self._approach_and_grasp(first)
        cell.set_vacuum(True)
        mv.hold(cfg.vacuum_s)
        if cell.cup_contacts(box) == 0:
            cell.set_vacuum(False)
            return Attempt.failed(Outcome.NO_SEAL, "no cup sealed on the face")
        t_grasp = cell.time
        # re-plan the loaded part with the box-in-tool transform physics actually gives
        p_t, R_t = cell.tool_pose()
        p_b, R_b = cell.box_pose(box)
        rel = relative_pose(p_t, R_t, p_b, R_b)
        loaded, rest = self._replan_loaded(box, p_b, R_b, rel, dest, face)
        if rest is None and self._carry_clear(rest_pred, box, rel):
            # the predicted plan, with the box where it sits in the cups (the descent is
            # corrected above the target anyway)
            fk = [[(p, R)] for p, R in self._fk_poses(rest_pred)]
            loaded, rest = (fk, labels_pred), rest_pred
        if rest is None:
            cell.set_vacuum(False)
            return Attempt.failed(Outcome.NO_PATH, "no path from the grasp to the bin", fatal=True)
        choice = self._load_level(box, rel, loaded[0], level)
        if choice is not None and choice.factor < MIN_CARRY_FACTOR:
            cell.set_vacuum(False)
            return Attempt.failed(
                Outcome.WEAK_GRIP,
                f"the cups that sealed reach safety factor {choice.factor:.2f} "
                f"at the slowest level (< {MIN_CARRY_FACTOR}): not lifted",
                fatal=True,
            )
        level = choice.level if choice is not None else level
        monitor = GraspMonitor()
        monitor.start(p_t, R_t, p_b, R_b)
        res = self._carry(box, rest, loaded[1], dest, level, monitor)
        if not res.ok:
            cell.set_vacuum(False)
            mv.hold(0.8)  # the box comes to rest where physics puts it
            return Attempt.failed(
                Outcome.SUCTION_LOST, f"{res.reason} at level {level.index}", level_used=level
            )
        cell.set_vacuum(False)
        mv.hold(cfg.release_s)
        t_rel = cell.time
        return Attempt(
            Outcome.PLACED,
            t_release=t_rel,
            transport_s=t_rel - t_grasp,
            reorient_s=res.by_label.get("reorient", 0.0) + staging_s,
            level=level.index,
            safety_factor=choice.factor if choice is not None else 0.0,
            slowed=res.slowed,
        )

    def _approach_and_grasp(self, first) -> None:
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
            if mv.sweep_collides(traj, None, None, clearance=APPROACH_CLEARANCE_M):
                # the spline through a waypoint's vias bows off the checked joint lines
                # (measured: over a slab's top edge at 0 mm, which pushed it off the
                # staging table): stop at every via instead, on exactly those lines
                approach = [np.asarray(q)[None] for wp in approach for q in np.asarray(wp)]
                traj = mv.trajectory(cell.arm_q(), approach, ["approach"] * len(approach), None)
            mv.run(traj)
        gentle = SpeedLevel(0, cfg.grasp_a_m_s2, cfg.grasp_v_m_s, 1.0)
        mv.run(mv.trajectory(cell.arm_q(), first[-1:], ["grasp"], gentle))

    def _carry(self, box: int, rest, labels, dest: PlaceTarget, level, monitor) -> MoveOutcome:
        """Run the loaded plan ``rest`` (its last waypoint the place descent) to above the
        target, re-measure the box in the cups and correct the descent for what it
        shifted on the way (a camera check in a real cell: held boxes creep a few tens
        of mm in the cups over a carry), then go down."""
        cell, mv = self.cell, self.mover
        q0 = cell.arm_q()
        rel0 = relative_pose(*cell.tool_pose(), *cell.box_pose(box))
        traj = mv.trajectory(q0, rest[:-1], labels[:-1], level, self.cfg.blend)
        if self.cfg.blend and mv.sweep_collides(traj, box, rel0):
            # the blended path leaves the checked vias and meets the cell between them:
            # stop at each via instead (joint-straight segments between close vias)
            traj = mv.trajectory(q0, rest[:-1], labels[:-1], level, False)
        res = mv.run(traj, monitor, box)
        if not res.ok:
            return res
        rel = relative_pose(*cell.tool_pose(), *cell.box_pose(box))
        fix = self._corrected_descent(box, dest, rel) or rest[-1:]
        res2 = mv.run(mv.trajectory(cell.arm_q(), fix, ["place"], level), monitor, box)
        res.ok, res.reason = res2.ok, res2.reason
        res.slowed = res.slowed or res2.slowed
        for k, v in res2.by_label.items():
            res.by_label[k] = res.by_label.get(k, 0.0) + v
        return res

    def _load_level(self, box: int, rel, tool_wps, level: SpeedLevel) -> LevelChoice | None:
        """The level to carry ``box`` at from the load on the cups that sealed (None: the
        check is off). ``rel`` is the box-in-tool pose, ``tool_wps`` the loaded path."""
        if not self.cfg.load_speed or not hasattr(self.cell, "cup_forces"):
            return None
        cell = self.cell
        force = np.asarray(cell.cup_forces(), float)
        on = force > 0
        grip = Grip(cell.box_mass(box), np.asarray(rel[0]), cell.cup_positions()[on], force[on])
        rots = [R for wp in tool_wps for _, R in wp]
        step = max(1, len(rots) // 12)
        self.load_choice = choose_level(
            grip, rots[::step] + rots[-1:], self.cfg.safety_factor, start=level.index
        )
        return self.load_choice

    def _fk_poses(self, joint_wps) -> list:
        """Tool poses at the joint waypoints' ends (for the load check of a staging carry)."""
        return [self.cell.ik.fk(np.asarray(w)[-1]) for w in joint_wps]

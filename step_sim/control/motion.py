"""Cartesian waypoints -> IK chain -> timed joint trajectory -> servo tracking in physics.

A *move* is a list of waypoints, each a list of via poses ending at that waypoint (the
arm rests at every waypoint and passes via poses without stopping). IK is solved along
the chain from the current configuration, so consecutive solutions stay on one branch;
a pose that does not converge, a branch jump, or an arm collision makes the plan fail
(that is how reach, joint limits and conveyor collisions are decided).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from step_sim.control._monitor_kernel import rigid_velocity
from step_sim.control.blend import blended_parametrize
from step_sim.control.cell import Cell
from step_sim.control.free_moves import FreeMoveChecks, Pose
from step_sim.control.measure import GraspMonitor
from step_sim.control.outcome import Outcome
from step_sim.control.speed import SPEED_LADDER, SpeedLevel
from step_sim.control.trajectory import (
    IRB2600_AMAX,
    IRB2600_VMAX,
    JointTrajectory,
    override_schedule,
    time_parametrize,
)

ONSET_OVERRIDE = 0.4
"""Speed override after a slip onset: the inertial load falls to 0.4^2 = 16 %."""
ONSET_RAMP_S = 0.3
"""Time over which the override comes down (s)."""


@dataclass
class MoveOutcome:
    """Result of running one trajectory in physics."""

    ok: bool
    """False when the grasp monitor reported a loss."""
    reason: str | None = None
    """Failure reason."""
    duration: float = 0.0
    """Simulated seconds spent (trajectory plus final settle)."""
    by_label: dict[str, float] = field(default_factory=dict)
    """Simulated seconds per segment label."""
    slowed: bool = False
    """The grasp monitor saw a slip begin and the speed override came down."""
    label: str = ""
    """The segment (``lift``, ``transport``, ``place``, ...) a loss happened in."""


APPROACH_CLEARANCE_M = 0.01
"""Distance (m) the arm keeps from every box until the press onto the face: contact
checks let a 2 mm graze through, and a graze pushes a free-standing box (measured: an
approach whose joint line passed over a 316 mm slab's top edge at 0 mm pushed it off the
staging table; the servo's tracking error at that moment was 6 mrad, ~8 mm at the tool)."""


def _fused(cell) -> bool:
    """Whether ``cell`` tracks references in one fused loop (``CellPaths.fused_steps``;
    cells without paths, such as test doubles, step one call at a time)."""
    return bool(getattr(getattr(cell, "paths", None), "fused_steps", False))


def interpolate_poses(a: Pose, b: Pose, n: int) -> list[Pose]:
    """n poses from a (exclusive) to b (inclusive): linear position, geodesic rotation."""
    Ra, Rb = np.asarray(a[1]), np.asarray(b[1])
    dR = Ra.T @ Rb
    angle = float(np.arccos(np.clip((np.trace(dR) - 1) / 2, -1.0, 1.0)))
    if angle > 1e-9:
        w = np.array([dR[2, 1] - dR[1, 2], dR[0, 2] - dR[2, 0], dR[1, 0] - dR[0, 1]])
        if np.linalg.norm(w) < 1e-9:  # 180 deg: axis from the symmetric part
            vals, vecs = np.linalg.eigh((dR + dR.T) / 2)
            axis = vecs[:, np.argmax(vals)]
        else:
            axis = w / np.linalg.norm(w)
    out = []
    for k in range(1, n + 1):
        f = k / n
        if angle > 1e-9:
            K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
            th = f * angle
            Rf = Ra @ (np.eye(3) + np.sin(th) * K + (1 - np.cos(th)) * K @ K)
        else:
            Rf = Ra
        out.append(((1 - f) * np.asarray(a[0]) + f * np.asarray(b[0]), Rf))
    return out


class Mover:
    """Plans and runs moves on a :class:`Cell`."""

    def __init__(self, cell: Cell, max_joint_jump: float = 1.0, tolerance: float = 2e-3):
        self.cell = cell
        self.checks = FreeMoveChecks(cell)
        """Collision checks between checked poses: timed sweeps, free moves, transits."""
        self.max_joint_jump = max_joint_jump
        """Largest joint change (rad) allowed between consecutive via poses (branch flip)."""
        self.tolerance = tolerance
        """Joint tracking error (rad) that ends the settle after a trajectory."""

    def plan(
        self,
        waypoints: Sequence[Sequence[Pose]],
        q_start: np.ndarray,
        box: int | None = None,
        free_first: bool = False,
        held: Pose | None = None,
        touch_from: int | None = None,
    ) -> list[np.ndarray] | None:
        """Joint waypoints (each an (m, 6) array of via configurations), or None.

        ``free_first``: the first pose may be far from ``q_start`` (a free joint move,
        e.g. the approach from home; checked for collisions every ``FREE_CHECK_RAD``
        along the joint path); every later pose must follow continuously.
        ``held``: ``box`` is carried at this box-in-tool pose and is collision-checked
        with the arm. ``touch_from``: ``box`` is to be grasped, and only the waypoints
        from this index on (the straight press onto the face) may touch it; before, and
        along the free move, it is an obstacle like any other (None: it may be touched
        everywhere).
        """
        q = np.asarray(q_start, float)
        out = []
        first = free_first
        self.last_failure = ""
        self.last_failure_kind: Outcome | None = None
        """Outcome the last failed plan stands for (IK_FAILED, NO_PATH, COLLISION)."""
        self.failed_waypoint: int | None = None
        """Index of the waypoint whose via pose failed (None: the plan succeeded)."""
        self.free_move_hit = False
        """Whether the last plan failed on its free joint move and that move's transit
        (the arm's start pose may be the trouble, not the target)."""
        for w_idx, wp in enumerate(waypoints):
            self.failed_waypoint = w_idx
            vias = []
            touch = box if touch_from is None or w_idx >= touch_from else None
            # before the press the gripper keeps APPROACH_CLEARANCE_M from every box
            clear = APPROACH_CLEARANCE_M if touch_from is not None and w_idx < touch_from else 0.0
            for pos, R in wp:
                q_from = q
                if first:
                    # a free move: start from postures facing the target (base joint turned
                    # toward it), so the arm reaches forward instead of folding over itself
                    res = self.cell.ik.solve_multi(pos, R, self._seeds(q, pos))
                else:
                    res = self.cell.ik.solve(pos, R, q, posture=q)
                jump = np.abs(res.q - q).max()
                if not res.converged:
                    self.last_failure = f"IK: {res.pos_err_m * 1000:.0f} mm / {res.rot_err_deg:.0f} deg off at {np.round(pos, 2).tolist()}"
                    self.last_failure_kind = Outcome.IK_FAILED
                    return None
                if jump > self.max_joint_jump and not first:
                    self.last_failure = f"branch jump {jump:.2f} rad at {np.round(pos, 2).tolist()}"
                    self.last_failure_kind = Outcome.NO_PATH
                    return None
                free, first = first, False
                where = "arm collision at"
                hit = self.cell.arm_collides(res.q, touch, held, clear)
                if not hit and free:
                    carried = box if held is not None else None
                    hit = self.checks.free_move_collides(q_from, res.q, carried, held, clear)
                    where = "arm collision on the free move to"
                    if hit:
                        transit = self.checks.transit(q_from, res.q, carried, held, clear)
                        if transit is not None:
                            vias.extend(transit)
                            hit = False

                if hit:
                    self.free_move_hit = where.endswith("free move to")
                    what = self.cell.collision.last_collision
                    self.last_failure = f"{where} {np.round(pos, 2).tolist()}" + (
                        f" ({what})" if what else ""
                    )
                    self.last_failure_kind = Outcome.COLLISION
                    return None
                q = res.q
                vias.append(q)
            out.append(np.array(vias))
        self.failed_waypoint = None
        return out

    def _seeds(self, q: np.ndarray, pos: np.ndarray) -> list[np.ndarray]:
        """Initial guesses for a free move: the current posture and the reference posture,
        each with the base joint turned toward the target."""
        base = self.cell.ik.base_pos
        az = float(np.arctan2(pos[1] - base[1], pos[0] - base[0]))
        out = []
        for ref in (self.cell.ik.posture, q):
            for wrist in (0.0, np.pi):
                s = np.array(ref, float)
                s[0] = az
                s[3] += wrist
                s[5] -= wrist
                out.append(s)
        return out

    def trajectory(
        self,
        q_start: np.ndarray,
        joint_wps: list[np.ndarray],
        labels: list[str],
        level: SpeedLevel | None,
        blend: bool = False,
    ) -> JointTrajectory:
        """Timed trajectory; ``level`` None = unloaded (joint limits and level-0 tool limits).

        ``blend``: one time-optimal trajectory through all waypoints (control/blend.py),
        at rest only at the ends; rest-to-rest segments where TOPP-RA finds none."""
        lv = level or SPEED_LADDER[0]
        args = ([np.asarray(q_start)] + joint_wps, IRB2600_VMAX, IRB2600_AMAX)
        limits = {"a_tool": lv.a_tool, "v_tool": lv.v_tool, "fk": self.cell.ik.fk_pos,
                  "labels": labels, "joint_scale": lv.joint_scale}  # fmt: skip
        if blend:
            traj = blended_parametrize(*args, **limits)
            if traj is not None:
                return traj
        return time_parametrize(*args, **limits)

    def run(
        self,
        traj: JointTrajectory,
        monitor: GraspMonitor | None = None,
        box: int | None = None,
        settle_max: float = 0.4,
    ) -> MoveOutcome:
        """Track ``traj`` with the servos; stops early if the monitor reports a loss.

        Once the monitor sees a slip begin (``monitor.onset``), the speed override comes
        down from 1 to ``ONSET_OVERRIDE`` over ``ONSET_RAMP_S`` (an industrial
        controller's override: the same path, slower, the inertial load on the seal
        falling with the override squared) and stays there to the end of the move."""
        cell = self.cell
        dt = cell.control_dt
        t0 = cell.time
        n = int(np.ceil(traj.duration / dt))
        by_label: dict[str, float] = {}
        q_end = traj.sample(traj.duration)[0]
        times = np.minimum(np.arange(1, n + 1) * dt, traj.duration)
        q_all, qd_all, _ = traj.sample(times) if n else (None, None, None)
        tau, rate, slowed, k = 0.0, 1.0, False, 0
        k_slow, slow = 0, None  # the step of the onset; the override's schedule from it
        duration = traj.duration
        if n > 0 and _fused(cell) and tau < duration - 1e-12:
            # the loop below, unslowed, in one call of the cell (CellPaths.fused_steps)
            clock = [tau]
            label_at, half_dt = traj.label_at, 0.5 * rate * dt

            def tick() -> bool:
                t = clock[0] = min(duration, clock[0] + dt)
                lab = label_at(t - half_dt)
                by_label[lab] = by_label.get(lab, 0.0) + dt
                return t < duration - 1e-12

            def check() -> str | None:
                reason = self._check(monitor, box)
                if reason:
                    return reason
                return "" if monitor is not None and monitor.onset else None

            k, reason = cell.track(q_all, qd_all, k, n, check, tick)
            tau = clock[0]
            if reason:
                lab = traj.label_at(tau)
                return MoveOutcome(False, reason, cell.time - t0, by_label, slowed, lab)
            slowed = reason == ""
        while tau < duration - 1e-12:
            if slowed:
                if slow is None:
                    k_slow = k
                    slow = override_schedule(traj, tau, rate, dt, ONSET_OVERRIDE, ONSET_RAMP_S)
                rates, taus, q_slow, qd_slow = slow
                j = k - k_slow
                rate, tau = rates[j], taus[j]
                q_ref, qd_ref = q_slow[j], qd_slow[j] * rate
            else:
                tau = min(duration, tau + dt)
                q_ref, qd_ref = q_all[min(k, n - 1)], qd_all[min(k, n - 1)]
            k += 1
            cell.step(q_ref, qd_ref)
            lab = traj.label_at(tau - 0.5 * rate * dt)
            by_label[lab] = by_label.get(lab, 0.0) + dt
            reason = self._check(monitor, box)
            if reason:
                return MoveOutcome(False, reason, cell.time - t0, by_label, slowed, lab)
            if monitor is not None and monitor.onset and not slowed:
                slowed = True
        # let the servos catch up before the next waypoint (counted as time, too)
        last = traj.labels[-1] if traj.labels else ""
        t_hold = 0.0
        while t_hold < settle_max and np.abs(cell.arm_q() - q_end).max() > self.tolerance:
            cell.step(q_end)
            t_hold += dt
            reason = self._check(monitor, box)
            if reason:
                return MoveOutcome(False, reason, cell.time - t0, by_label, label=last)
        by_label[last] = by_label.get(last, 0.0) + t_hold
        return MoveOutcome(True, None, cell.time - t0, by_label, slowed)

    def hold(self, seconds: float, q: np.ndarray | None = None) -> None:
        """Hold a configuration (default: the current one) for ``seconds``."""
        q = self.cell.arm_q() if q is None else q
        n = int(round(seconds / self.cell.control_dt))
        if n > 0 and _fused(self.cell):
            left = [n]

            def tick() -> bool:
                left[0] -= 1
                return left[0] > 0

            refs = np.asarray(q, float)[None]
            self.cell.track(refs, np.zeros_like(refs), 0, 1, lambda: None, tick)
            return
        for _ in range(n):
            self.cell.step(q)

    def _check(self, monitor: GraspMonitor | None, box: int | None) -> str | None:
        if monitor is None or box is None:
            return None
        c = self.cell
        if hasattr(c, "carry_errors"):  # the physics cell's one-call form of the below
            return monitor.judge(*c.carry_errors(box, *monitor.reference))
        p_t, R_t = c.tool_pose()
        p_b, R_b = c.box_pose(box)
        v_t, w_t = c.tool_velocity()
        # velocity the box centre would have if it were rigidly held
        v_rigid = rigid_velocity(v_t, w_t, p_t, p_b)
        cups = c.sealed_cups() if hasattr(c, "sealed_cups") else c.cup_contacts(box)
        return monitor.update(p_t, R_t, p_b, R_b, cups, v_rigid, c.box_velocity(box))

"""The :class:`~step_sim.control.cell.Cell` protocol on a dm_control physics of the cell.

Works with the sim layer's composer entities (``sim.arm.Arm``, ``sim.gripper.SuctionGripper``,
``sim.boxes.Box``), whether they sit in the full ``PackingTask`` or in a small test scene.
Hot paths use raw MuJoCo ids (``physics.bind`` is resolved once); the gripper's
``update_seal`` runs before every physics step, as the seal model requires. The planning
collision check is a part the cell owns, :attr:`PhysicsCell.collision`
(:class:`~step_sim.control.arm_collision.ArmCollision`, built from the ids the cell
resolves), which answers ``Cell.arm_collides`` and keeps the last hit's diagnostics.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from step_sim.control._monitor_kernel import carry_errors
from step_sim.control.arm_collision import ArmCollision
from step_sim.control.arm_model import SUCTION_SITE, home_q, ik_arm_model
from step_sim.control.cell_paths import FAST, CellPaths
from step_sim.control.ik import IKSolver

ARM_JOINTS = tuple(f"joint{i}_joint" for i in range(1, 7))


def _run_or_ids(ids: np.ndarray) -> slice | np.ndarray:
    """``ids`` as a slice where they are one ascending run of consecutive integers, else
    the ids themselves (both index the same elements)."""
    ids = np.asarray(ids, int)
    if ids.size and np.array_equal(ids, np.arange(ids[0], ids[0] + ids.size)):
        return slice(int(ids[0]), int(ids[0]) + ids.size)
    return ids


class PhysicsCell:
    """Control-rate access to arm, gripper and boxes in one ``mjcf.Physics``."""

    def __init__(
        self,
        physics,
        arm,
        gripper,
        boxes: Sequence,
        staging: tuple[np.ndarray, float] | None = None,
        substeps: int = 2,
        step_fn: Callable[[int], None] | None = None,
        paths: CellPaths = FAST,
    ):
        self.physics = physics
        self.m = physics.model.ptr
        self.d = physics.data.ptr
        self.arm, self.gripper, self.boxes = arm, gripper, list(boxes)
        self.substeps = substeps
        self.control_dt = substeps * float(self.m.opt.timestep)
        self.step_fn = step_fn
        """Advances n physics steps (the task's own ``step``, which refreshes the seal and
        runs the belt); None = refresh the seal and ``mj_step`` here."""
        self.on_step: Callable[[], None] | None = None
        self._qadr = np.array([self.m.jnt_qposadr[physics.bind(j).element_id] for j in arm.joints])
        self._vadr = np.array([self.m.jnt_dofadr[physics.bind(j).element_id] for j in arm.joints])
        self._act = np.array([physics.bind(a).element_id for a in arm.actuators])
        # optional velocity feed-forward actuators (ctrl = planned joint velocity)
        vel = getattr(arm, "velocity_actuators", None) or []
        self._vel_act = np.array([physics.bind(a).element_id for a in vel if a is not None], int)
        self._site = int(physics.bind(gripper.tool_site).element_id)
        self._box_body = [int(physics.bind(b.geom).element_id) for b in self.boxes]
        self._box_body = [int(self.m.geom_bodyid[g]) for g in self._box_body]
        self._box_geom = [int(physics.bind(b.geom).element_id) for b in self.boxes]
        gripper.register_boxes(physics, self.boxes)
        self._vac = np.array([physics.bind(a).element_id for a in gripper.vacuum_actuators])
        # the same ids as slices where they are one ascending run (they are in the cell's
        # MJCF): a slice reads and writes without numpy's fancy indexing (every step)
        self._q_ix, self._act_ix = _run_or_ids(self._qadr), _run_or_ids(self._act)
        self._vel_ix, self._vac_ix = _run_or_ids(self._vel_act), _run_or_ids(self._vac)
        base = int(self.m.body_rootid[self.m.jnt_bodyid[physics.bind(arm.joints[0]).element_id]])
        robot_bodies = {
            b for b in range(self.m.nbody) if self.m.body_rootid[b] == base and b != base
        }
        # the arm's base link: first body of the arm's subtree (does not move)
        root_body = int(
            self.m.body_parentid[self.m.jnt_bodyid[physics.bind(arm.joints[0]).element_id]]
        )
        robot_bodies.discard(root_body)
        self.paths = paths
        self.collision = ArmCollision(
            self.m, self.d, self._qadr, self._site, self._box_geom, robot_bodies,
            planning_model=paths.planning_model,
        )  # fmt: skip
        """The planning collision check (:meth:`arm_collides`) and its last hit."""
        self._v_tool, self._v_box = np.zeros(6), np.zeros(6)
        """Buffers of :meth:`carry_errors`' velocities (angular, linear)."""
        model = ik_arm_model()
        mujoco.mj_kinematics(self.m, self.d)
        self.ik = IKSolver(
            model,
            SUCTION_SITE,
            ARM_JOINTS,
            arm.velocity_limits,
            posture=home_q(model),
            base_pos=self.d.xpos[root_body].copy(),
            base_R=self.d.xmat[root_body].reshape(3, 3).copy(),
            # tight: consecutive via solutions must not carry mm-level IK noise into the
            # path's second derivative (the tool acceleration bound uses it)
            refine_pos=5e-5,
            refine_rot_deg=0.02,
        )
        self._staging = staging

    # ---- time and arm -------------------------------------------------------------
    @property
    def time(self) -> float:
        return float(self.d.time)

    def arm_q(self) -> np.ndarray:
        return self.d.qpos[self._q_ix].copy()

    def arm_collides(
        self, q: np.ndarray, box: int | None, held=None, clearance: float = 0.0
    ) -> bool:
        """``Cell.arm_collides``, answered by :attr:`collision` (its diagnostics:
        ``collision.last_collision``, ``last_collision_boxes``, ``carried_collision``)."""
        return self.collision.collides(q, box, held, clearance)

    def step(self, q_ref: np.ndarray, qd_ref: np.ndarray | None = None) -> None:
        ctrl = self.d.ctrl
        ctrl[self._act_ix] = q_ref
        if self._vel_act.size:
            ctrl[self._vel_ix] = 0.0 if qd_ref is None else qd_ref
        if self.step_fn is not None:
            self.step_fn(self.substeps)
        else:
            for _ in range(self.substeps):
                self.gripper.update_seal(self.physics)
                mujoco.mj_step(self.m, self.d)
        # a NaN or inf anywhere makes the sum non-finite (one reduction: this runs every step)
        if not math.isfinite(float(self.d.qpos.sum())):
            self._nan_state()
        if self.on_step is not None:
            self.on_step()

    def track(
        self, q_all: np.ndarray, qd_all: np.ndarray, k: int, n: int, check, tick
    ) -> tuple[int, str | None]:
        """Steps ``k``.. of the references ``q_all`` / ``qd_all`` (row ``min(k, n - 1)``)
        as :meth:`step` takes them, one loop that calls MuJoCo directly
        (``CellPaths.fused_steps``): servo, seal, belt, stepping and the divergence checks
        in the order :meth:`step` and the task's ``step`` run them. After every step
        ``tick()`` (the mover's segment clock: False once the trajectory is done) and
        ``check()`` (the grasp monitor: a loss reason, or None; the loop also stops at a
        slip onset, which ``check`` reports as ``""``). Returns (steps taken, reason)."""
        step = self._fused_step() or self.step
        last = n - 1
        while True:
            row = k if k < last else last
            step(q_all[row], qd_all[row])
            k += 1
            more = tick()
            reason = check()
            if reason is not None:
                return k, reason
            if not more:
                return k, None

    def _fused_step(self) -> Callable[[np.ndarray, np.ndarray], None] | None:
        """One :meth:`step` (references, seal, belt, MuJoCo, divergence checks) bound to
        the raw model and data, for :meth:`track`; None where the per-step path must run
        (a video hook on ``on_step``, substeps, a stepper that is not the task's)."""
        task = getattr(getattr(self.step_fn, "func", None), "__self__", None)
        if task is None or self.substeps != 1 or self.on_step is not None:
            return None
        m, d, physics = self.m, self.d, self.physics
        ctrl, qpos = d.ctrl, d.qpos
        act_ix, vel_ix, has_vel = self._act_ix, self._vel_ix, bool(self._vel_act.size)
        seal, belt = self.gripper.update_seal, task._belt_control
        step1, step2 = mujoco.mj_step1, mujoco.mj_step2
        warnings = d.warning.number
        bad_qacc, bad_qpos = task.bad_warnings
        isfinite = math.isfinite

        def step(q_ref: np.ndarray, qd_ref: np.ndarray) -> None:
            ctrl[act_ix] = q_ref
            if has_vel:
                ctrl[vel_ix] = qd_ref
            before = warnings[bad_qacc] + warnings[bad_qpos]
            seal(physics)
            belt(physics, d, m)
            step2(m, d)
            step1(m, d)
            if warnings[bad_qacc] + warnings[bad_qpos] > before:
                task.diverged(d)
            if not isfinite(float(qpos.sum())):
                self._nan_state()

        return step

    def _nan_state(self) -> None:
        """Raise the divergence error of a step that left a NaN or inf in the state."""
        from step_sim.errors import SimulationError

        raise SimulationError(f"physics diverged at t={self.time:.3f} s (NaN state)")

    # ---- gripper ------------------------------------------------------------------
    def set_vacuum(self, on: bool) -> None:
        self.gripper.set_vacuum(self.physics, on)

    def sealed_cups(self) -> int:
        """Cups whose vacuum pulls this step (the seal model sets a cup's ctrl to 0 when
        it is off every face), a per-step cheap stand-in for :meth:`cup_contacts` while
        one box is held."""
        return int(np.count_nonzero(self.d.ctrl[self._vac_ix] > 0.0))

    def cup_forces(self) -> np.ndarray:
        """(6,) holding force (N) each cup's vacuum achieves now: the seal model's ctrl
        (seal efficiency of the face under the cup, 0 off the face) times the actuator's
        ideal force (a per-cup vacuum switch in a real cell)."""
        return self.d.ctrl[self._vac] * self.m.actuator_gainprm[self._vac, 0]

    def cup_positions(self) -> np.ndarray:
        """(6, 2) cup centres in the suction-site frame (x, y; m), from the model."""
        p, R = self.tool_pose()
        ids = [int(self.physics.bind(s).element_id) for s in self.gripper.cup_sites]
        return ((self.d.site_xpos[ids] - p) @ R)[:, :2]

    def seal_efficiency(self, box: int, face: str) -> float:
        """Share of the ideal cup force the seal model gives on ``face`` of ``box`` (its
        surface category; a real cell knows it from vision or order data)."""
        return float(self.gripper.seal.efficiency(self.boxes[box].spec.category(face)))

    def box_mass(self, box: int) -> float:
        """Mass of ``box`` (kg), as a real cell knows it (order data or payload check)."""
        return float(self.m.body_mass[self._box_body[box]])

    def cup_contacts(self, box: int) -> int:
        target = self.boxes[box]
        return sum(
            1 for c in self.gripper.cup_contacts(self.physics) if c is not None and c[0] is target
        )

    def tool_pose(self) -> tuple[np.ndarray, np.ndarray]:
        return self.d.site_xpos[self._site].copy(), self.d.site_xmat[self._site].reshape(
            3, 3
        ).copy()

    def tool_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        v = np.zeros(6)
        mujoco.mj_objectVelocity(self.m, self.d, mujoco.mjtObj.mjOBJ_SITE, self._site, v, 0)
        return v[3:], v[:3]

    def carry_errors(self, box: int, ref_p: np.ndarray, ref_R: np.ndarray) -> tuple:
        """What the grasp monitor judges every physics step of a carry, in one compiled
        call (:func:`~step_sim.control._monitor_kernel.carry_errors`): (slip m, turn rad)
        of ``box`` in the tool since the grasp pose ``ref_p, ref_R`` (box in tool), its
        lag (m/s) behind the velocity a rigidly held box centre would have, and the
        sealed cups. The same numbers as :meth:`GraspMonitor.update` over
        :meth:`tool_pose`, :meth:`box_pose`, :meth:`tool_velocity`,
        :meth:`box_velocity` and :meth:`sealed_cups`, without their copies."""
        d, b, vt, vb = self.d, self._box_body[box], self._v_tool, self._v_box
        mujoco.mj_objectVelocity(self.m, d, mujoco.mjtObj.mjOBJ_SITE, self._site, vt, 0)
        mujoco.mj_objectVelocity(self.m, d, mujoco.mjtObj.mjOBJ_BODY, b, vb, 0)
        return carry_errors(
            d.site_xpos, d.site_xmat, d.xpos, d.xmat, d.ctrl, self._site, b, self._vac,
            vt, vb, ref_p, ref_R,
        )  # fmt: skip

    # ---- boxes --------------------------------------------------------------------
    def box_pose(self, box: int) -> tuple[np.ndarray, np.ndarray]:
        b = self._box_body[box]
        return self.d.xpos[b].copy(), self.d.xmat[b].reshape(3, 3).copy()

    def box_velocity(self, box: int) -> np.ndarray:
        return self._box_twist(box)[3:]

    def box_spin(self, box: int) -> np.ndarray:
        """The box's angular velocity (rad/s, world axes)."""
        return self._box_twist(box)[:3]

    def _box_twist(self, box: int) -> np.ndarray:
        v = np.zeros(6)
        mujoco.mj_objectVelocity(
            self.m, self.d, mujoco.mjtObj.mjOBJ_BODY, self._box_body[box], v, 0
        )
        return v

    def box_half_extents(self, box: int) -> np.ndarray:
        return self.m.geom_size[self._box_geom[box]].copy()

    def staging_pose(self) -> tuple[np.ndarray, float]:
        if self._staging is None:
            from step_sim.errors import ConfigError

            raise ConfigError("this cell has no staging table")
        return np.asarray(self._staging[0], float), float(self._staging[1])


def elliptic_friction(physics, impratio: float = 10.0) -> None:
    """Elliptic friction cones with a high impratio on the compiled model.

    With MuJoCo's default pyramidal cones a box held by the suction cups creeps across
    them (measured 0.70 mm/s under its own weight in a side grasp, 25+ mm during fast
    moves) although every cup is sealed: soft-contact regularization, not physics. With
    elliptic cones and impratio 10 the creep drops to 0.03 mm/s, so a suction loss is a
    real detachment. Applied only if the cell model has not set it already.
    """
    opt = physics.model.ptr.opt
    if opt.cone != mujoco.mjtCone.mjCONE_ELLIPTIC:
        opt.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
        opt.impratio = max(float(opt.impratio), impratio)


def task_cell(
    env, substeps: int = 1, stiff_friction: bool = True, paths: CellPaths = FAST
) -> PhysicsCell:
    """A :class:`PhysicsCell` on a ``step_sim.sim.load(...)`` environment (after reset),
    running the hot-path implementations ``paths``."""
    task, physics = env.task, env.physics
    if stiff_friction:
        elliptic_friction(physics)
    return PhysicsCell(
        physics,
        task.arm,
        task.gripper,
        task.boxes,
        staging=(np.asarray(task.staging_top_center, float), 0.0),
        substeps=substeps,
        step_fn=functools.partial(task.step, physics),
        paths=paths,
    )

"""Inverse kinematics of the suction site with mink.

Differential IK iterated to convergence: a :class:`mink.FrameTask` on the suction site,
a light :class:`mink.PostureTask` towards a reference posture (keeps the wrist away from
flips and picks the elbow-up branch), :class:`mink.ConfigurationLimit` (joint ranges)
and :class:`mink.VelocityLimit` (datasheet speeds, which also bound the step per
iteration), solved by daqp. It works on an arm-only model (nv = 6, base at its own
origin); targets in the cell's world frame are mapped through the arm base pose.

Reachability, joint limits and (optionally) collisions are therefore decided here, by
kinematics, never by a table: :meth:`IKSolver.solve` reports ``converged = False``.
"""

from __future__ import annotations

from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, replace

import mink
import mujoco
import numpy as np

from step_sim.control.ik_newton import NewtonIK
from step_sim.control.trajectory import IRB2600_VMAX
from step_sim.errors import ModelError, unknown_name


@dataclass(frozen=True)
class IKResult:
    """Outcome of one IK solve."""

    q: np.ndarray
    """Joint configuration (rad), arm joint order."""
    pos_err_m: float
    """Remaining position error of the site (m)."""
    rot_err_deg: float
    """Remaining orientation error of the site (deg)."""
    converged: bool
    """Both errors within tolerance and the configuration within joint limits."""
    iterations: int
    """Iterations used."""


VIA_NEWTON_ITERS = 8
"""Newton steps a path's next via gets before the QP solve takes over."""
VIA_TURN_RAD = 0.5
"""Orientation change (rad) beyond which a target is no path's next via (QP solve)."""
FREE_NEWTON_ITERS = 40
"""Newton steps from each seed of a free move (0.25 rad at most each: any posture)."""
CACHE_SOLVES = 1024
"""Solves :meth:`IKSolver.solve` keeps (least recently used ones are dropped)."""
STALL_GAIN = 0.9
"""Error ratio over ``IKSolver.stall_iters`` above which a solve counts as stalled."""


def _key(a) -> bytes | None:
    """Exact, hashable form of an array argument (None stays None)."""
    return None if a is None else np.asarray(a, float).tobytes()


def _converged(near) -> IKResult:
    """The IKResult of a converged Newton solve (:class:`~.ik_newton.NewtonResult`)."""
    return IKResult(near.q, near.pos_err_m, float(np.rad2deg(near.rot_err)), True, near.iterations)


def _se3(pos: np.ndarray, R: np.ndarray) -> mink.SE3:
    return mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(np.asarray(R)), pos)


class IKSolver:
    """Site-pose IK for a serial arm model (all joints of ``model`` are the arm's)."""

    def __init__(
        self,
        model: mujoco.MjModel,
        site: str,
        joint_names: Sequence[str],
        vmax: np.ndarray = IRB2600_VMAX,
        *,
        posture: np.ndarray | None = None,
        base_pos: np.ndarray | None = None,
        base_R: np.ndarray | None = None,
        pos_tol: float = 1e-3,
        rot_tol_deg: float = 1.0,
        refine_pos: float | None = None,
        refine_rot_deg: float | None = None,
        dt: float = 0.05,
        max_iters: int = 300,
        stall_iters: int = 30,
    ):
        if mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site) < 0:
            names = [model.site(i).name for i in range(model.nsite)]
            raise unknown_name("site", site, names)
        if model.nq != len(joint_names) or model.nv != len(joint_names):
            raise ModelError(
                f"IK model must hold only the {len(joint_names)} arm joints; has nq={model.nq}"
            )
        self.model = model
        self.site = site
        self.joint_names = list(joint_names)
        self.config = mink.Configuration(model)
        self.frame = mink.FrameTask(site, "site", position_cost=1.0, orientation_cost=1.0)
        self.posture_task = mink.PostureTask(model, cost=1e-3)
        self.posture = np.asarray(posture if posture is not None else np.zeros(model.nq))
        self.limits = [
            mink.ConfigurationLimit(model),
            mink.VelocityLimit(model, dict(zip(joint_names, vmax, strict=True))),
        ]
        self.base_pos = np.zeros(3) if base_pos is None else np.asarray(base_pos, float)
        self.base_R = np.eye(3) if base_R is None else np.asarray(base_R, float).reshape(3, 3)
        self.pos_tol, self.rot_tol = pos_tol, np.deg2rad(rot_tol_deg)
        # iterate on towards these (tighter) errors while it still helps; acceptance
        # stays pos_tol / rot_tol
        self.refine_pos = pos_tol if refine_pos is None else refine_pos
        self.refine_rot = self.rot_tol if refine_rot_deg is None else np.deg2rad(refine_rot_deg)
        self.dt, self.max_iters = dt, max_iters
        self.stall_iters = stall_iters
        """A solve still outside tolerance that has not cut its error by STALL_GAIN over
        this many iterations gives up (unreachable poses stall against a joint limit or a
        singularity; without this each one ran all ``max_iters``)."""
        self._lo = model.jnt_range[:, 0]
        self._hi = model.jnt_range[:, 1]
        self._newton = NewtonIK(model, mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, site))
        """Newton steps for a path's next via (:mod:`.ik_newton`), tried before the QP."""
        self._cache: OrderedDict = OrderedDict()
        self.use_newton = True
        """False: every solve runs the QP iteration (the reference the Newton path is
        tested against)."""

    def to_base(self, pos, R) -> tuple[np.ndarray, np.ndarray]:
        """World pose -> arm base frame."""
        Rt = self.base_R.T
        return Rt @ (np.asarray(pos) - self.base_pos), Rt @ np.asarray(R).reshape(3, 3)

    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Site pose in the world frame at configuration q."""
        self.config.update(np.asarray(q, float))
        sid = self.model.site(self.site).id
        p = self.config.data.site_xpos[sid].copy()
        R = self.config.data.site_xmat[sid].reshape(3, 3).copy()
        return self.base_pos + self.base_R @ p, self.base_R @ R

    def fk_pos(self, q: np.ndarray) -> np.ndarray:
        """Site position (world) at q, for trajectory tool limits."""
        return self.fk(q)[0]

    def _errors(self, pos, R) -> tuple[float, float]:
        sid = self.model.site(self.site).id
        p = self.config.data.site_xpos[sid]
        Rc = self.config.data.site_xmat[sid].reshape(3, 3)
        dR = Rc.T @ R
        ang = float(np.arccos(np.clip((np.trace(dR) - 1.0) / 2.0, -1.0, 1.0)))
        return float(np.linalg.norm(p - pos)), ang

    def solve(
        self, pos, R, q_init: np.ndarray | None = None, posture: np.ndarray | None = None
    ) -> IKResult:
        """IK for a world-frame site pose from ``q_init`` (see :meth:`_solve`), memoized on
        its exact inputs: a planner asks the same poses again and again (grasp variants
        share their approach, retries their carry; in 12 calibration trials 36 % of the
        solves and 69 % of the multi-seed solves repeated one already made), and a solve
        is a deterministic function of its inputs."""
        key = (_key(pos), _key(R), _key(q_init), _key(posture), self.use_newton)
        return self._memo(key, lambda: self._solve(pos, R, q_init, posture))

    def _memo(self, key, compute) -> IKResult:
        hit = self._cache.get(key)
        if hit is None:
            hit = compute()
            self._cache[key] = hit
            if len(self._cache) > CACHE_SOLVES:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
        return replace(hit, q=hit.q.copy())

    def _solve(
        self, pos, R, q_init: np.ndarray | None = None, posture: np.ndarray | None = None
    ) -> IKResult:
        """IK for a world-frame site pose (position m, rotation matrix) from ``q_init``.

        ``posture`` overrides the reference posture; passing the previous configuration
        of a path keeps redundant directions (the wrist near joint 5 = 0) from drifting.
        With both ``posture`` and ``q_init`` (a path's next via) Newton steps
        (:class:`~step_sim.control.ik_newton.NewtonIK`) are tried first.
        """
        pos_b, R_b = self.to_base(pos, R)
        q0 = self.posture if q_init is None else np.asarray(q_init, float)
        if self.use_newton and posture is not None and q_init is not None:
            # following a path from the previous via: Newton steps reach the same branch's
            # solution (1.98 against 4.49 ms a solve, measured); where they do not, the QP
            # solve below decides
            near = self._newton.solve(
                pos_b, R_b, q0, self.refine_pos, self.refine_rot, VIA_NEWTON_ITERS, VIA_TURN_RAD
            )
            if near.converged:
                return _converged(near)
        self.config.update(np.clip(q0, self._lo, self._hi))
        self.frame.set_target(_se3(pos_b, R_b))
        self.posture_task.set_target(self.posture if posture is None else np.asarray(posture))
        # following a path: a weaker pull (it only has to fix the redundant directions)
        self.posture_task.set_cost(1e-3 if posture is None else 1e-4)
        tasks = [self.frame, self.posture_task]
        it = 0
        e_p, e_r = self._errors(pos_b, R_b)
        best = np.inf
        history = [e_p + 0.1 * e_r]
        while it < self.max_iters and (e_p > self.refine_pos or e_r > self.refine_rot):
            outside = e_p > self.pos_tol or e_r > self.rot_tol
            if outside and it >= self.stall_iters:
                if history[-1] > STALL_GAIN * history[-1 - self.stall_iters]:
                    break  # stalled short of the target
            if e_p <= self.pos_tol and e_r <= self.rot_tol:
                score = e_p + 0.1 * e_r
                if score > 0.9 * best:
                    break  # accepted and no longer improving (e.g. near a singularity)
                best = score
            try:
                v = mink.solve_ik(
                    self.config, tasks, self.dt, "daqp", damping=1e-3, limits=self.limits
                )
            except mink.NoSolutionFound:
                break
            self.config.integrate_inplace(v, self.dt)
            it += 1
            e_p, e_r = self._errors(pos_b, R_b)
            history.append(e_p + 0.1 * e_r)
        q = self.config.q.copy()
        within = bool(np.all(q >= self._lo - 1e-6) and np.all(q <= self._hi + 1e-6))
        ok = within and e_p <= self.pos_tol and e_r <= self.rot_tol
        return IKResult(q, e_p, float(np.rad2deg(e_r)), ok, it)

    def solve_multi(self, pos, R, seeds: Sequence[np.ndarray]) -> IKResult:
        """First converged solve over several initial guesses (else the best failure);
        memoized like :meth:`solve` (see :meth:`_solve_multi`)."""
        key = (_key(pos), _key(R), tuple(_key(q) for q in seeds), self.use_newton, "multi")
        return self._memo(key, lambda: self._solve_multi(pos, R, seeds))

    def _solve_multi(self, pos, R, seeds: Sequence[np.ndarray]) -> IKResult:
        """First converged solve over several initial guesses (else the best failure).

        From each seed Newton steps run first (up to ``FREE_NEWTON_ITERS``); where they do
        not converge inside the joint ranges the QP solve runs from that seed. On 66
        recorded free-move solves (12 calibration trials) this returned the QP's result
        on every one. Repeated seeds are tried once."""
        best: IKResult | None = None
        pos_b, R_b = self.to_base(pos, R)
        tried: set[bytes] = set()
        for q0 in seeds:
            # a seed equal to one tried gives the same solve (deterministic): skip it. The
            # mover's seeds are the current and the reference posture, turned; from home
            # they coincide, and a free move that does not converge (a grasp candidate
            # out of reach) cost every seed's Newton and QP iterations twice: 279 of 777
            # free-move solves of 60 calibration trials, 23.6 of their 104 s
            seed_key = _key(q0)
            if seed_key in tried:
                continue
            tried.add(seed_key)
            res = None
            if self.use_newton:
                near = self._newton.solve(
                    pos_b, R_b, np.asarray(q0, float), self.refine_pos, self.refine_rot,
                    FREE_NEWTON_ITERS,
                )  # fmt: skip
                if near.converged:
                    res = _converged(near)
            if res is None:
                res = self._solve(pos, R, q0)
            if res.converged:
                return res
            if best is None or res.pos_err_m + 0.01 * res.rot_err_deg < (
                best.pos_err_m + 0.01 * best.rot_err_deg
            ):
                best = res
        assert best is not None
        return best

"""Newton steps on the site pose: the IK of a path's next via, near the previous one.

A path's vias lie a few mm and a few degrees apart, so from the previous via's
configuration the exact solution on the same branch is a short distance away. Gauss-
Newton on the 6 x 6 site Jacobian (damped near singularities) converges there
quadratically, in 2-4 steps of ~20 us each, where the QP-based differential IK of
:mod:`step_sim.control.ik` needs ~6 QP solves of ~1 ms. It is a local method like that
one, so it lands on the same branch; it gives up (and says why) instead of guessing when
it does not converge quickly, leaves the joint ranges, or is asked for a large turn
(:class:`NewtonStatus`), and the caller then runs the QP solve.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import mujoco
import numpy as np

MAX_STEP_RAD = 0.25
"""Largest joint change of one Newton step (rad): a longer step is scaled down to it."""
DAMPING = 1e-6
"""Levenberg damping of the normal equations (keeps a near-singular wrist step finite)."""


class NewtonStatus(enum.Enum):
    """How a Newton solve ended."""

    CONVERGED = "converged"
    """Within tolerance and inside the joint ranges."""
    LEFT_RANGE = "left_range"
    """An iterate left a joint range (the QP solve, which keeps to the ranges, may still
    find a solution from the same start)."""
    TURN = "turn"
    """The start was more than ``max_turn_rad`` away in orientation: not tried."""
    STALLED = "stalled"
    """Not within tolerance after ``max_iters`` steps (an unreachable pose, or a start
    too far away)."""


@dataclass(frozen=True)
class NewtonResult:
    status: NewtonStatus
    """How the solve ended."""
    q: np.ndarray
    """Joint configuration (rad): the solution, or the iterate with the smallest error."""
    pos_err_m: float
    """Site position error (m) at ``q``."""
    rot_err: float
    """Site orientation error (rad) at ``q``."""
    iterations: int
    """Newton steps taken."""

    @property
    def converged(self) -> bool:
        return self.status is NewtonStatus.CONVERGED


def rotation_error(R_target: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, float]:
    """(axis * angle rotating R onto R_target, in the frame both are given in; angle)."""
    E = R_target @ R.T
    c = (E[0, 0] + E[1, 1] + E[2, 2] - 1.0) / 2.0
    angle = math.acos(min(1.0, max(-1.0, c)))
    v = 0.5 * np.array([E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1]])
    s = math.sin(angle)
    if angle < 1e-9:
        return v, angle
    return v * (angle / s), angle


class NewtonIK:
    """Newton solver for one site of an arm-only model (nq = nv = number of joints)."""

    def __init__(self, model: mujoco.MjModel, site_id: int):
        self.model = model
        self.data = mujoco.MjData(model)
        self.site_id = site_id
        self._lo, self._hi = model.jnt_range[:, 0], model.jnt_range[:, 1]
        self._jp = np.zeros((3, model.nv))
        self._jr = np.zeros((3, model.nv))

    def _pose(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = self.data
        d.qpos[:] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)
        return d.site_xpos[self.site_id], d.site_xmat[self.site_id].reshape(3, 3)

    def solve(
        self,
        pos,
        R,
        q0: np.ndarray,
        tol_pos: float,
        tol_rot: float,
        max_iters: int = 8,
        max_turn: float = np.inf,
    ) -> NewtonResult:
        """Newton steps from ``q0`` toward the site pose (``pos``, ``R`` in the model's
        frame) until within ``tol_pos`` (m) / ``tol_rot`` (rad), at most ``max_iters``;
        a start more than ``max_turn`` (rad) off in orientation is not tried."""
        q = np.array(q0, float)
        best = (np.inf, q.copy(), np.inf, np.inf)
        for it in range(max_iters + 1):
            p, Rc = self._pose(q)
            dp = pos - p
            dr, angle = rotation_error(R, Rc)
            e_p = math.sqrt(float(dp @ dp))
            if it == 0 and angle > max_turn:
                return NewtonResult(NewtonStatus.TURN, q, e_p, angle, 0)
            outside = bool(np.any(q < self._lo) or np.any(q > self._hi))
            if outside:
                return NewtonResult(NewtonStatus.LEFT_RANGE, q, e_p, angle, it)
            score = e_p + 0.1 * angle
            if score < best[0]:
                best = (score, q.copy(), e_p, angle)
            if e_p <= tol_pos and angle <= tol_rot:
                return NewtonResult(NewtonStatus.CONVERGED, q, e_p, angle, it)
            if it == max_iters:
                break
            mujoco.mj_jacSite(self.model, self.data, self._jp, self._jr, self.site_id)
            J = np.vstack([self._jp, self._jr])
            e = np.concatenate([dp, dr])
            dq = np.linalg.solve(J.T @ J + DAMPING * np.eye(len(q)), J.T @ e)
            big = float(np.abs(dq).max())
            if big > MAX_STEP_RAD:
                dq *= MAX_STEP_RAD / big
            q = q + dq
        return NewtonResult(NewtonStatus.STALLED, best[1], best[2], best[3], it)

"""Blended, time-optimal parametrization of a whole loaded path (toppra).

:func:`~step_sim.control.trajectory.time_parametrize` stops the arm at every waypoint
(rest-to-rest segments). An industrial controller blends through them: here the joint via
points of all waypoints become one C2 path q(s) (cubic spline over chord-length knots, at
rest only at its two ends), and TOPP-RA (Pham & Pham 2018, the ``toppra`` package) finds
the fastest s(t) under

- joint speed and acceleration limits (datasheet / documented assumption, scaled by the
  level's ``joint_scale``),
- the level's tool acceleration bound: p'(s) s'' + p''(s) s'^2, each world component
  within ``a_tool / sqrt(3)`` so that its norm stays within ``a_tool``,
- the level's tool speed bound: |p'(s)| s' <= ``v_tool``,

p(s) being the tool position from forward kinematics (finite differences along s). The
result is cut at the waypoints into labelled pieces, so per-segment times (reorient,
transport) are still measured. Where TOPP-RA finds no parametrization the caller falls
back to rest-to-rest segments.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import toppra
from toppra.constraint import (
    DiscretizationType,
    JointAccelerationConstraint,
    JointVelocityConstraint,
    LinearConstraint,
    canlinear_colloc_to_interpolate,
)

from step_sim.control.trajectory import JointTrajectory, _path

GRID_POINTS = 150
"""TOPP-RA grid size along the path (more = closer to the continuous optimum)."""
JOINT_ACCEL_MARGIN = 0.88
"""Share of the joint acceleration limits given to TOPP-RA: between grid points the
constant path acceleration meets a changing q''(s), and sampled trajectories overshot the
limit by up to 10 % at 150 grid points (tests/control/test_blend.py)."""
_FD_STEP = 1e-4
"""Finite-difference step in s for the tool derivatives."""


class ToolLimits(LinearConstraint):
    """Tool acceleration (per component, a / sqrt(3)) and speed bounds along q(s)."""

    def __init__(self, fk: Callable[[np.ndarray], np.ndarray], a_tool: float, v_tool: float):
        super().__init__()
        self.fk, self.a_tool, self.v_tool = fk, float(a_tool), float(v_tool)
        self.identical = True
        self.discretization_type = DiscretizationType.Interpolation

    def _p(self, path, s: np.ndarray) -> np.ndarray:
        return np.array([self.fk(q) for q in path(np.clip(s, 0.0, path.duration))])

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        s = np.asarray(gridpoints, float)
        h = _FD_STEP * max(path.duration, 1e-9)
        p0, pp, pm = self._p(path, s), self._p(path, s + h), self._p(path, s - h)
        d1 = (pp - pm) / (2 * h)
        d2 = (pp - 2 * p0 + pm) / h**2
        n = len(s)
        a = np.zeros((n, 4))
        b = np.zeros((n, 4))
        a[:, :3], b[:, :3] = d1, d2
        b[:, 3] = (d1**2).sum(axis=1)
        F = np.zeros((7, 4))
        F[:3, :3], F[3:6, :3], F[6, 3] = np.eye(3), -np.eye(3), 1.0
        lim = self.a_tool / np.sqrt(3.0)
        g = np.array([lim] * 6 + [self.v_tool**2])
        # interpolation: each bound holds at both ends of every grid interval with that
        # interval's path acceleration (collocation overshot the tool bound by ~20 %)
        return canlinear_colloc_to_interpolate(
            a, b, np.zeros((n, 4)), F, g, None, None, s, identical=True
        )


@dataclass
class Piece:
    """A stretch of a blended trajectory between two waypoints (Segment-like)."""

    traj: object
    """toppra's trajectory (``eval``, ``evald``, ``evaldd``)."""
    t0: float
    """Start of the piece on the blended trajectory (s)."""
    duration: float
    """Piece duration (s)."""

    @property
    def q0(self) -> np.ndarray:
        return np.asarray(self.traj(self.t0), float)

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        tt = self.t0 + np.clip(np.asarray(t, float), 0.0, self.duration)
        tt = np.clip(tt, 0.0, self.traj.duration)
        q = np.asarray(self.traj(tt), float).reshape(len(tt), -1)
        qd = np.asarray(self.traj(tt, 1), float).reshape(len(tt), -1)
        qdd = np.asarray(self.traj(tt, 2), float).reshape(len(tt), -1)
        return q, qd, qdd


def blended_parametrize(
    waypoints: Sequence[np.ndarray],
    vmax: np.ndarray,
    amax: np.ndarray,
    *,
    a_tool: float,
    v_tool: float,
    fk: Callable[[np.ndarray], np.ndarray],
    labels: Sequence[str] | None = None,
    joint_scale: float = 1.0,
) -> JointTrajectory | None:
    """One time-optimal trajectory through all via points of ``waypoints`` (the first is
    the start configuration), at rest only at both ends; None if TOPP-RA fails."""
    wps = [np.atleast_2d(np.asarray(w, float)) for w in waypoints]
    pts = [wps[0][-1:]]
    ends = []  # index of each waypoint's last point in the stacked array
    count = 1
    for w in wps[1:]:
        pts.append(w)
        count += len(w)
        ends.append(count - 1)
    points = np.vstack(pts)
    keep = [0] + [
        i for i in range(1, len(points)) if np.abs(points[i] - points[i - 1]).max() > 1e-6
    ]
    if len(keep) < 2:
        return None
    spline = _path(points[keep], fk)
    knots = spline.x
    kept = np.asarray(keep)
    # path parameter at each waypoint's end (its last kept point)
    end_s = [float(knots[np.searchsorted(kept, e, side="right") - 1]) for e in ends]
    path = toppra.SplineInterpolator(knots, spline(knots), bc_type="natural")
    v = np.asarray(vmax, float) * joint_scale
    a = np.asarray(amax, float) * joint_scale * JOINT_ACCEL_MARGIN
    acc = JointAccelerationConstraint(np.column_stack([-a, a]))
    acc.set_discretization_type(DiscretizationType.Interpolation)
    constraints = [
        JointVelocityConstraint(np.column_stack([-v, v])),
        acc,
        ToolLimits(fk, a_tool, v_tool),
    ]
    grid = np.unique(np.concatenate([np.linspace(0.0, 1.0, GRID_POINTS), knots]))
    algo = toppra.algorithm.TOPPRA(constraints, path, gridpoints=grid, solver_wrapper="seidel")
    try:
        out = algo.compute_parameterization(0.0, 0.0)
        traj = algo.compute_trajectory(0.0, 0.0)
    except Exception:  # noqa: BLE001 - toppra raises plain errors on infeasible problems
        return None
    if traj is None or out is None or out[1] is None:
        return None
    if not np.isfinite(traj.duration) or traj.duration <= 0:
        return None
    # time at each grid point (constant path acceleration between them, as the
    # parametrizer does), then at each waypoint's end
    sd = np.sqrt(np.maximum(np.asarray(out[1], float), 0.0))
    ds = np.diff(grid)
    times = np.concatenate([[0.0], np.cumsum(2 * ds / np.maximum(sd[:-1] + sd[1:], 1e-12))])
    times *= traj.duration / times[-1]
    cuts = [0.0] + [float(np.interp(se, grid, times)) for se in end_s]
    cuts[-1] = float(traj.duration)
    pieces = [
        Piece(traj, t0, max(0.0, t1 - t0)) for t0, t1 in zip(cuts[:-1], cuts[1:], strict=True)
    ]
    return JointTrajectory(pieces, labels)

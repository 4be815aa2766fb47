"""Joint-space time parametrization of waypoint paths.

The path is piecewise linear in joint space through the waypoints. Each segment is a
rest-to-rest trapezoidal (or triangular) time scaling ``q(t) = q0 + s(t) * dq`` with
``s`` going 0 -> 1, so all joints start and stop together (synchronized) and the tool
moves along one smooth curve per segment. The profile of ``s`` is the fastest one that
satisfies, exactly and at every instant:

- joint speed   ``|dq_j| * s'  <= vmax_j``   (datasheet, :data:`IRB2600_VMAX`)
- joint accel.  ``|dq_j| * s'' <= amax_j``   (documented assumption, :data:`IRB2600_AMAX`)
- tool accel.   ``|p'(s) s'' + p''(s) s'^2| <= a_tool`` bounded by
  ``max|p'| * a_s + max|p''| * v_s^2 <= a_tool``, with ``p(s)`` the tool position from a
  forward-kinematics callable sampled along the segment (finite differences), and
- tool speed    ``max|p'| * v_s <= v_tool``,

where ``a_tool`` and ``v_tool`` come from a :class:`~step_sim.control.speed.SpeedLevel`.
Rest-to-rest segments are slower than blended ones but keep every bound exact and
make the suction load at each waypoint predictable (the box is still when released).
"""

from __future__ import annotations

import bisect
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from step_sim.errors import ConfigError

# ABB IRB 2600-20/1.65 product specification (3HAC035959-001), "Axis movement":
# max axis speeds 175, 175, 175, 360, 360, 500 deg/s.
IRB2600_VMAX = np.deg2rad([175.0, 175.0, 175.0, 360.0, 360.0, 500.0])
# ABB does not publish joint accelerations. Assumption: each axis reaches its top
# speed in about 0.3 s (axes 1-3) / 0.25 s (wrist), i.e. ~580 / ~1440 / 2000 deg/s^2,
# typical of 20 kg-class arms (QuickMove ramps); documented here, not measured.
IRB2600_AMAX = np.deg2rad([580.0, 580.0, 580.0, 1440.0, 1440.0, 2000.0])


@dataclass(frozen=True)
class Segment:
    """One rest-to-rest segment: a C2 joint path q(s), s in [0, 1], and its time scaling.

    Two points give a straight joint-space line; more points (via points the motion
    passes without stopping) give a natural cubic spline over chord-length knots.
    """

    path: CubicSpline
    """q(s); ``path(s, 1)`` and ``path(s, 2)`` are dq/ds and d2q/ds2."""
    v_s: float
    """Peak path speed ds/dt (1/s)."""
    a_s: float
    """Path acceleration d2s/dt2 during ramps (1/s^2)."""
    t_ramp: float
    """Duration of each ramp (s)."""
    duration: float
    """Total segment duration (s)."""

    @property
    def q0(self) -> np.ndarray:
        return self.path(0.0)

    def scaling(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, s', s'') at times t (s) since the segment start, clipped to [0, duration]."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        tr, T, a = self.t_ramp, self.duration, self.a_s
        if T == 0.0:
            z = np.zeros_like(t)
            return np.ones_like(t), z, z
        v_peak = a * tr
        s = np.where(
            t < tr,
            0.5 * a * t**2,
            np.where(
                t <= T - tr,
                0.5 * a * tr**2 + v_peak * (t - tr),
                1.0 - 0.5 * a * (T - t) ** 2,
            ),
        )
        sd = np.where(t < tr, a * t, np.where(t <= T - tr, v_peak, a * (T - t)))
        sdd = np.where(t < tr, a, np.where(t <= T - tr, 0.0, -a))
        return np.clip(s, 0.0, 1.0), sd, sdd

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd) at times t since the segment start; shapes (len(t), n)."""
        s, sd, sdd = self.scaling(t)
        d1, d2 = self.path(s, 1), self.path(s, 2)
        return self.path(s), sd[:, None] * d1, sdd[:, None] * d1 + (sd**2)[:, None] * d2


def _profile(v_s: float, a_s: float) -> tuple[float, float, float, float]:
    """Fastest rest-to-rest profile over unit distance: (v_peak, a, t_ramp, duration)."""
    if v_s * v_s >= a_s:  # triangular: the peak speed is never reached
        t_ramp = float(np.sqrt(1.0 / a_s))
        return a_s * t_ramp, a_s, t_ramp, 2.0 * t_ramp
    t_ramp = v_s / a_s
    return v_s, a_s, t_ramp, 1.0 / v_s + t_ramp


def _path(points: np.ndarray, fk: Callable[[np.ndarray], np.ndarray] | None = None) -> CubicSpline:
    """Natural cubic spline through ``points`` (m, n) over normalized chord-length knots.

    With ``fk`` the chords are measured at the tool (plus 5 cm per radian of joint
    travel, so pure wrist turns still advance s): the tool then moves at a nearly
    constant speed along s, which lets the tool speed limit be used fully.
    """
    # drop repeated points (zero-length chords would make the spline's derivatives blow up)
    keep = [0] + [
        i for i in range(1, len(points)) if np.abs(points[i] - points[i - 1]).max() > 1e-6
    ]
    if len(keep) < 2:
        keep = [0, len(points) - 1]
    elif keep[-1] != len(points) - 1:
        keep[-1] = len(points) - 1
    points = points[keep]
    chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if fk is not None and len(points) > 2:
        tool = np.array([fk(q) for q in points])
        chords = np.linalg.norm(np.diff(tool, axis=0), axis=1) + 0.05 * chords
    total = chords.sum()
    if total <= 1e-12:
        knots = np.linspace(0.0, 1.0, len(points))
    else:
        knots = np.concatenate([[0.0], np.cumsum(chords)]) / total
        knots = np.maximum.accumulate(knots + np.arange(len(knots)) * 1e-12)
        knots /= knots[-1]
    return CubicSpline(knots, points, bc_type="natural", axis=0)


def _bounds(values: np.ndarray, margin: float) -> np.ndarray:
    return margin * np.abs(values).max(axis=0)


def path_derivative_bounds(
    fk: Callable[[np.ndarray], np.ndarray], path: CubicSpline, samples: int = 33
) -> tuple[float, float]:
    """max |dp/ds| and max |d2p/ds2| of the tool position along q(s) (finite diffs)."""
    s = np.linspace(0.0, 1.0, samples)
    p = np.array([fk(q) for q in path(s)])
    h = s[1] - s[0]
    d1 = np.gradient(p, h, axis=0, edge_order=2)
    d2 = np.gradient(d1, h, axis=0, edge_order=2)
    return 1.1 * float(np.linalg.norm(d1, axis=1).max()), 1.1 * float(
        np.linalg.norm(d2, axis=1).max()
    )


class JointTrajectory:
    """A timed joint trajectory: segments that start and end at rest."""

    def __init__(self, segments: Sequence[Segment], labels: Sequence[str] | None = None):
        self.segments = list(segments)
        self.labels = list(labels) if labels is not None else [""] * len(self.segments)
        self.starts = np.concatenate([[0.0], np.cumsum([g.duration for g in self.segments])])
        self._starts_list = self.starts.tolist()

    @property
    def duration(self) -> float:
        """Total duration (s)."""
        return float(self.starts[-1])

    def segment_time(self, label: str) -> float:
        """Summed duration of the segments carrying ``label`` (s)."""
        return float(
            sum(
                g.duration
                for g, lab in zip(self.segments, self.labels, strict=True)
                if lab == label
            )
        )

    def label_at(self, t: float) -> str:
        """Label of the segment running at time t."""
        # bisect on a list: the same index as np.searchsorted(side="right"), without
        # numpy's per-call overhead (this runs every physics step)
        i = bisect.bisect_right(self._starts_list, float(t)) - 1
        return self.labels[min(max(i, 0), len(self.segments) - 1)]

    def sample(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd) at time(s) t; shapes (..., n_joints)."""
        t_arr = np.atleast_1d(np.asarray(t, dtype=float))
        idx = np.searchsorted(self.starts, t_arr, side="right") - 1
        idx = np.clip(idx, 0, len(self.segments) - 1)
        n = self.segments[0].q0.shape[0]
        q = np.empty((t_arr.size, n))
        qd = np.empty_like(q)
        qdd = np.empty_like(q)
        for i, seg in enumerate(self.segments):
            m = idx == i
            if m.any():
                q[m], qd[m], qdd[m] = seg.state(t_arr[m] - self.starts[i])
        if np.ndim(t) == 0:
            return q[0], qd[0], qdd[0]
        return q, qd, qdd


def _segment(
    points: np.ndarray,
    vmax: np.ndarray,
    amax: np.ndarray,
    a_tool: float | None,
    v_tool: float | None,
    fk: Callable[[np.ndarray], np.ndarray] | None,
) -> Segment:
    path = _path(points, fk)
    if np.abs(points - points[0]).max() <= 1e-12:
        return Segment(path, 0.0, 0.0, 0.0, 0.0)
    s = np.linspace(0.0, 1.0, 65)
    # a straight line is exact; a spline gets 10 % for what the sample grid misses
    margin = 1.0 if len(points) == 2 else 1.1
    d1, d2 = _bounds(path(s, 1), margin), _bounds(path(s, 2), margin)
    moving = d1 > 1e-12
    # joint speed: d1 * v_s <= vmax ; joint accel: d1 * a_s + d2 * v_s^2 <= amax
    v_s = float(np.min(vmax[moving] / d1[moving]))
    v_s = min(v_s, float(np.min(np.sqrt(amax[moving] / np.maximum(d2[moving], 1e-12)) / 2.0**0.5)))
    a_s = float(np.min((amax[moving] - d2[moving] * v_s**2) / d1[moving]))
    if fk is not None and (a_tool is not None or v_tool is not None):
        t1, t2 = path_derivative_bounds(fk, path)
        if v_tool is not None and t1 > 0:
            v_s = min(v_s, v_tool / t1)
        if a_tool is not None:
            # time-scale by k (v_s * k, a_s * k^2) until the tool bound holds
            demand = t1 * a_s + t2 * v_s * v_s
            if demand > a_tool:
                k2 = a_tool / demand
                v_s, a_s = v_s * np.sqrt(k2), a_s * k2
    v_peak, a, t_ramp, T = _profile(v_s, a_s)
    return Segment(path, v_peak, a, t_ramp, T)


def time_parametrize(
    waypoints: Sequence[np.ndarray],
    vmax: np.ndarray = IRB2600_VMAX,
    amax: np.ndarray = IRB2600_AMAX,
    *,
    a_tool: float | None = None,
    v_tool: float | None = None,
    fk: Callable[[np.ndarray], np.ndarray] | None = None,
    labels: Sequence[str] | None = None,
    joint_scale: float = 1.0,
) -> JointTrajectory:
    """Time-parametrize a path through ``waypoints``, at rest at each waypoint.

    A waypoint is a configuration (n,) or an array (m, n) of via points ending at the
    waypoint: segment i runs from the end of waypoint i-1 through the via points of
    waypoint i without stopping. ``a_tool``/``v_tool`` (m/s^2, m/s) bound the tool's
    Cartesian acceleration/speed and need ``fk`` (q -> tool position, m).
    ``joint_scale`` in (0, 1] scales the joint limits. ``labels[i]`` names segment i
    (e.g. "reorient", "transport").
    """
    wps = [np.atleast_2d(np.asarray(w, dtype=float)) for w in waypoints]
    if len(wps) < 2:
        raise ConfigError(f"need at least 2 waypoints, got {len(wps)}")
    if not 0.0 < joint_scale <= 1.0:
        raise ConfigError(f"joint_scale must be in (0, 1], got {joint_scale}")
    if (a_tool is not None or v_tool is not None) and fk is None:
        raise ConfigError("a tool limit (a_tool/v_tool) needs an fk callable")
    if labels is not None and len(labels) != len(wps) - 1:
        raise ConfigError(f"need {len(wps) - 1} segment labels, got {len(labels)}")
    vmax = np.asarray(vmax, dtype=float) * joint_scale
    amax = np.asarray(amax, dtype=float) * joint_scale
    segments = []
    for prev, nxt in zip(wps[:-1], wps[1:], strict=True):
        points = np.vstack([prev[-1:], nxt])
        segments.append(_segment(points, vmax, amax, a_tool, v_tool, fk))
    return JointTrajectory(segments, labels)


def override_schedule(
    traj: JointTrajectory, tau: float, rate: float, dt: float, floor: float, ramp_s: float
) -> tuple[list[float], list[float], np.ndarray, np.ndarray]:
    """The rest of ``traj`` under a speed override that comes down from ``rate`` at path
    time ``tau`` to ``floor`` over ``ramp_s`` (from 1): per control step of ``dt`` the
    rate and the path time, and the reference q and qd (at full rate) there, sampled in
    one vectorized evaluation rather than one per step."""
    rates, taus = [], []
    while tau < traj.duration - 1e-12:
        rate = max(floor, rate - dt * (1.0 - floor) / ramp_s)
        tau = min(traj.duration, tau + rate * dt)
        rates.append(rate)
        taus.append(tau)
    q, qd, _ = traj.sample(np.asarray(taus))
    return rates, taus, q, qd

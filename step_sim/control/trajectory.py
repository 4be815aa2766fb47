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

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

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
    """One rest-to-rest joint-space segment with a trapezoidal time scaling of s in [0, 1]."""

    q0: np.ndarray
    """Start configuration (rad)."""
    dq: np.ndarray
    """Joint displacement to the end configuration (rad)."""
    v_s: float
    """Peak path speed ds/dt (1/s)."""
    a_s: float
    """Path acceleration d2s/dt2 during ramps (1/s^2)."""
    t_ramp: float
    """Duration of each ramp (s)."""
    duration: float
    """Total segment duration (s)."""

    def scaling(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(s, s', s'') at times t (s) since the segment start, clipped to [0, duration]."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        tr, T, a = self.t_ramp, self.duration, self.a_s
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
        if T == 0.0:
            s = np.ones_like(t)
        return s, sd, sdd


def _profile(v_s: float, a_s: float) -> tuple[float, float, float, float]:
    """Fastest rest-to-rest profile over unit distance: (v_peak, a, t_ramp, duration)."""
    if v_s * v_s >= a_s:  # triangular: the peak speed is never reached
        t_ramp = float(np.sqrt(1.0 / a_s))
        return a_s * t_ramp, a_s, t_ramp, 2.0 * t_ramp
    t_ramp = v_s / a_s
    return v_s, a_s, t_ramp, 1.0 / v_s + t_ramp


def path_derivative_bounds(
    fk: Callable[[np.ndarray], np.ndarray], q0: np.ndarray, dq: np.ndarray, samples: int = 17
) -> tuple[float, float]:
    """max |dp/ds| and max |d2p/ds2| of the tool position along q0 + s*dq (finite diffs)."""
    s = np.linspace(0.0, 1.0, samples)
    p = np.array([fk(q0 + si * dq) for si in s])
    h = s[1] - s[0]
    d1 = np.gradient(p, h, axis=0)
    d2 = np.gradient(d1, h, axis=0)
    # 10 % margin for what the sampling grid misses between samples.
    return 1.1 * float(np.linalg.norm(d1, axis=1).max()), 1.1 * float(
        np.linalg.norm(d2, axis=1).max()
    )


class JointTrajectory:
    """A timed joint trajectory through waypoints (rest at each waypoint)."""

    def __init__(self, segments: Sequence[Segment], labels: Sequence[str] | None = None):
        self.segments = list(segments)
        self.labels = list(labels) if labels is not None else [""] * len(self.segments)
        self.starts = np.concatenate([[0.0], np.cumsum([g.duration for g in self.segments])])

    @property
    def duration(self) -> float:
        """Total duration (s)."""
        return float(self.starts[-1])

    def segment_time(self, label: str) -> float:
        """Summed duration of the segments carrying ``label`` (s)."""
        return float(
            sum(
                g.duration
                for g, lab in zip(self.segments, self.labels, strict=False)
                if lab == label
            )
        )

    def sample(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd) at time(s) t; shapes (..., n_joints)."""
        t_arr = np.atleast_1d(np.asarray(t, dtype=float))
        idx = np.clip(
            np.searchsorted(self.starts, t_arr, side="right") - 1, 0, len(self.segments) - 1
        )
        n = self.segments[0].q0.shape[0]
        q = np.empty((t_arr.size, n))
        qd = np.empty_like(q)
        qdd = np.empty_like(q)
        for i, seg in enumerate(self.segments):
            m = idx == i
            if not m.any():
                continue
            s, sd, sdd = seg.scaling(t_arr[m] - self.starts[i])
            q[m] = seg.q0 + s[:, None] * seg.dq
            qd[m] = sd[:, None] * seg.dq
            qdd[m] = sdd[:, None] * seg.dq
        if np.ndim(t) == 0:
            return q[0], qd[0], qdd[0]
        return q, qd, qdd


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
    """Time-parametrize the piecewise-linear joint path through ``waypoints``.

    ``a_tool``/``v_tool`` (m/s^2, m/s) bound the tool's Cartesian acceleration/speed and
    need ``fk`` (q -> tool position, m). ``joint_scale`` (0, 1] scales the joint limits.
    ``labels[i]`` names segment i (waypoint i -> i+1), e.g. "reorient", "transport".
    """
    wps = [np.asarray(w, dtype=float) for w in waypoints]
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
    for q0, q1 in zip(wps[:-1], wps[1:], strict=False):
        dq = q1 - q0
        moving = np.abs(dq) > 1e-12
        if not moving.any():
            segments.append(Segment(q0, dq, 0.0, 0.0, 0.0, 0.0))
            continue
        v_s = float(np.min(vmax[moving] / np.abs(dq[moving])))
        a_s = float(np.min(amax[moving] / np.abs(dq[moving])))
        if fk is not None and (a_tool is not None or v_tool is not None):
            d1, d2 = path_derivative_bounds(fk, q0, dq)
            if v_tool is not None and d1 > 0:
                v_s = min(v_s, v_tool / d1)
            if a_tool is not None:
                # Time-scale by k (v_s*k, a_s*k^2) until the acceleration bound holds.
                demand = d1 * a_s + d2 * v_s * v_s
                if demand > a_tool:
                    k2 = a_tool / demand
                    v_s, a_s = v_s * np.sqrt(k2), a_s * k2
        v_peak, a, t_ramp, T = _profile(v_s, a_s)
        segments.append(Segment(q0, dq, v_peak, a, t_ramp, T))
    return JointTrajectory(segments, labels)

"""Compiled (numba) arithmetic of :meth:`GraspMonitor.update`, which runs every physics
step of a carry: the slip of the box in the tool since the grasp, its turn and its lag
behind the velocity a rigidly held box would have. In numpy these are ~15 small array
calls (~40 us a step on this machine, a fifth of a loaded step); compiled, ~1 us.
Without numba the same function runs as Python (tests/control/test_measure.py checks it
against ``relative_pose`` / ``rotation_angle``).
"""

from __future__ import annotations

import math

import numpy as np

from step_sim.jit import njit


@njit(cache=True)
def slip_turn_lag(p_t, R_t, p_b, R_b, ref_p, ref_R, v_rigid, v_b):  # pragma: no cover
    """(slip m, turn rad, lag m/s): |R_t^T (p_b - p_t) - ref_p|, the angle of
    ref_R^T (R_t^T R_b), and |v_b - v_rigid| (3-vectors, 3 x 3 rotations)."""
    slip2 = 0.0
    for i in range(3):
        acc = 0.0
        for j in range(3):
            acc += R_t[j, i] * (p_b[j] - p_t[j])
        slip2 += (acc - ref_p[i]) ** 2
    # trace(ref_R^T R_rel) = sum_ij ref_R[i, j] R_rel[i, j], R_rel = R_t^T R_b
    tr = 0.0
    for i in range(3):
        for j in range(3):
            rel = 0.0
            for k in range(3):
                rel += R_t[k, i] * R_b[k, j]
            tr += ref_R[i, j] * rel
    c = min(1.0, max(-1.0, (tr - 1.0) / 2.0))
    lag2 = 0.0
    for i in range(3):
        lag2 += (v_b[i] - v_rigid[i]) ** 2
    return math.sqrt(slip2), math.acos(c), math.sqrt(lag2)


@njit(cache=True)
def rigid_velocity(v_t, w_t, p_t, p_b):  # pragma: no cover
    """Velocity of the point ``p_b`` rigidly attached to a frame at ``p_t`` moving at
    linear ``v_t`` and angular ``w_t``: v_t + w_t x (p_b - p_t)."""
    r0, r1, r2 = p_b[0] - p_t[0], p_b[1] - p_t[1], p_b[2] - p_t[2]
    out = np.empty(3)
    out[0] = v_t[0] + w_t[1] * r2 - w_t[2] * r1
    out[1] = v_t[1] + w_t[2] * r0 - w_t[0] * r2
    out[2] = v_t[2] + w_t[0] * r1 - w_t[1] * r0
    return out


@njit(cache=True)
def carry_errors(
    site_xpos, site_xmat, xpos, xmat, ctrl, site, body, vac, v_tool, v_box, ref_p, ref_R
):  # pragma: no cover
    """(slip m, turn rad, lag m/s, sealed cups) of a held box from the raw MjData arrays:
    :func:`slip_turn_lag` of the tool site ``site`` and box body ``body`` (rows of the
    (n, 3) positions and (n, 9) rotations), with the box lagging behind
    :func:`rigid_velocity` of the tool, and the vacuum actuators among ``vac`` (ids into
    ``ctrl``) whose ctrl pulls. ``v_tool`` and ``v_box`` are ``mj_objectVelocity``'s
    6-vectors (angular, then linear). One call where the step used six."""
    p_t, R_t = site_xpos[site], site_xmat[site].reshape(3, 3)
    p_b, R_b = xpos[body], xmat[body].reshape(3, 3)
    v_rigid = rigid_velocity(v_tool[3:], v_tool[:3], p_t, p_b)
    slip, turn, lag = slip_turn_lag(p_t, R_t, p_b, R_b, ref_p, ref_R, v_rigid, v_box[3:])
    cups = 0
    for i in vac:
        if ctrl[i] > 0.0:
            cups += 1
    return slip, turn, lag, cups

"""Independent numpy kinematics of the ABB IRB 2600-20/1.65 (no MuJoCo).

The published chain (ABB IRB 2600 product specification 3HAC035959-001 / data sheet
ROB0142EN): d1 = 0.445, a1 = 0.150, a2 = 0.700, a3 = 0.115, d4 = 0.795, d6 = 0.085 m.
Forward kinematics is a product of exponentials over the six joint screws at the zero
(calibration) pose: lower arm vertical, forearm horizontal along +x, flange facing +x.
It is written from the datasheet numbers alone so that it can check the MJCF body tree
(`assets/irb2600/irb2600.xml`) independently. The flange frame's +z points out of the
flange, like the MJCF ``attachment_site``.

``solve_ik`` is a small damped-least-squares position+orientation solver used for
reachability sweeps of the cell layout; the motion layer uses mink for real IK.
"""

from __future__ import annotations

import numpy as np

D1, A1, A2, A3, D4, D6 = 0.445, 0.150, 0.700, 0.115, 0.795, 0.085
"""Joint origins from the base (m), ABB IRB 2600-20/1.65 datasheet."""

JOINT_RANGES_DEG = np.array(
    [[-180, 180], [-95, 155], [-180, 75], [-400, 400], [-120, 120], [-400, 400]], float
)
"""Axis working ranges (deg), datasheet."""
JOINT_RANGES = np.deg2rad(JOINT_RANGES_DEG)
VELOCITY_LIMITS_DEG = np.array([175, 175, 175, 360, 360, 500], float)
"""Maximum axis speeds (deg/s), datasheet."""
VELOCITY_LIMITS = np.deg2rad(VELOCITY_LIMITS_DEG)
PAYLOAD_KG = 20.0
"""Rated handling capacity (kg), datasheet."""
JOINT_NAMES = tuple(f"joint{i}_joint" for i in range(1, 7))

_WRIST_Z = D1 + A2 + A3
# (axis direction, point on axis) of each joint at the zero pose, base frame
_AXES = np.array([[0, 0, 1], [0, 1, 0], [0, 1, 0], [1, 0, 0], [0, 1, 0], [1, 0, 0]], float)
_POINTS = np.array(
    [
        [0, 0, 0],
        [A1, 0, D1],
        [A1, 0, D1 + A2],
        [A1, 0, _WRIST_Z],
        [A1 + D4, 0, _WRIST_Z],
        [A1 + D4, 0, _WRIST_Z],
    ],
    float,
)
# flange pose at the zero configuration: +z of the flange frame along base +x
_M = np.eye(4)
_M[:3, :3] = np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float)
_M[:3, 3] = [A1 + D4 + D6, 0, _WRIST_Z]


def _skew(w: np.ndarray) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])


def _screw_exp(w: np.ndarray, p: np.ndarray, theta: float) -> np.ndarray:
    """Homogeneous transform of a rotation by theta about the line (w, through p)."""
    k = _skew(w)
    r = np.eye(3) + np.sin(theta) * k + (1 - np.cos(theta)) * (k @ k)  # Rodrigues
    t = np.eye(4)
    t[:3, :3] = r
    t[:3, 3] = p - r @ p
    return t


def fk(q: np.ndarray, tool: np.ndarray | None = None) -> np.ndarray:
    """Flange (or tool, if a 4x4 flange->tool transform is given) pose in the base frame."""
    q = np.asarray(q, float)
    if q.shape != (6,):
        raise ValueError(f"q must have shape (6,), got {q.shape}")
    t = np.eye(4)
    for w, p, th in zip(_AXES, _POINTS, q, strict=True):
        t = t @ _screw_exp(w, p, th)
    t = t @ _M
    return t @ tool if tool is not None else t


def jacobian(q: np.ndarray, tool: np.ndarray | None = None) -> np.ndarray:
    """Geometric 6x6 Jacobian [linear; angular] of the flange/tool point, base frame."""
    q = np.asarray(q, float)
    pos = fk(q, tool)[:3, 3]
    jac = np.zeros((6, 6))
    t = np.eye(4)
    for i, (w, p) in enumerate(zip(_AXES, _POINTS, strict=True)):
        wi = t[:3, :3] @ w
        pi = t[:3, :3] @ p + t[:3, 3]
        jac[:3, i] = np.cross(wi, pos - pi)
        jac[3:, i] = wi
        t = t @ _screw_exp(w, p, q[i])
    return jac


def _rot_error(r: np.ndarray, r_target: np.ndarray) -> np.ndarray:
    """Rotation vector taking r to r_target (world frame)."""
    dr = r_target @ r.T
    angle = np.arccos(np.clip((np.trace(dr) - 1) / 2, -1.0, 1.0))
    if angle < 1e-9:
        return np.zeros(3)
    axis = np.array([dr[2, 1] - dr[1, 2], dr[0, 2] - dr[2, 0], dr[1, 0] - dr[0, 1]])
    n = np.linalg.norm(axis)
    if n < 1e-9:  # angle ~ pi: pick the axis from the symmetric part
        axis = np.sqrt(np.clip((np.diag(dr) + 1) / 2, 0, None))
        n = np.linalg.norm(axis)
    return axis / n * angle


def solve_ik(
    target: np.ndarray,
    q0: np.ndarray,
    tool: np.ndarray | None = None,
    iters: int = 200,
    tol: float = 1e-4,
    damping: float = 1e-3,
) -> tuple[np.ndarray, bool]:
    """Damped least-squares IK for a 4x4 target; returns (q, converged within limits)."""
    q = np.clip(np.asarray(q0, float).copy(), JOINT_RANGES[:, 0], JOINT_RANGES[:, 1])
    for _ in range(iters):
        t = fk(q, tool)
        err = np.concatenate([target[:3, 3] - t[:3, 3], _rot_error(t[:3, :3], target[:3, :3])])
        if np.linalg.norm(err[:3]) < tol and np.linalg.norm(err[3:]) < 10 * tol:
            return q, True
        jac = jacobian(q, tool)
        dq = jac.T @ np.linalg.solve(jac @ jac.T + damping * np.eye(6), err)
        q = np.clip(q + dq, JOINT_RANGES[:, 0], JOINT_RANGES[:, 1])
    return q, False


__all__ = [
    "D1",
    "A1",
    "A2",
    "A3",
    "D4",
    "D6",
    "JOINT_NAMES",
    "JOINT_RANGES",
    "JOINT_RANGES_DEG",
    "VELOCITY_LIMITS",
    "VELOCITY_LIMITS_DEG",
    "PAYLOAD_KG",
    "fk",
    "jacobian",
    "solve_ik",
]

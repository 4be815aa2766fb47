"""Independent checks for packing tests: a voxel grid and an LP point-in-hull test; a
random policy's episode played to its end."""

from __future__ import annotations

import numpy as np
from scipy.optimize import linprog


def in_hull_lp(points: np.ndarray, p: np.ndarray) -> bool:
    """p is a convex combination of points (feasibility LP; independent of support.py)."""
    n = len(points)
    if n == 0:
        return False
    a_eq = np.vstack([points.T, np.ones(n)])
    b_eq = np.append(p, 1.0)
    res = linprog(np.zeros(n), A_eq=a_eq, b_eq=b_eq, bounds=[(0, None)] * n, method="highs")
    return res.status == 0


class Voxels:
    """Occupancy of a bin as voxels, filled by placements, checking each one."""

    def __init__(self, size) -> None:
        self.size = tuple(size)
        self.occ = np.zeros(self.size, dtype=bool)

    def add(self, size, position) -> None:
        sx, sy, sz = size
        x, y, z = position
        L, W, H = self.size
        assert 0 <= x and 0 <= y and 0 <= z and x + sx <= L and y + sy <= W and z + sz <= H
        column = self.occ[x : x + sx, y : y + sy, z:]
        assert not column.any(), "overlap, or something above blocks the top-down path"
        if z > 0:
            below = self.occ[x : x + sx, y : y + sy, z - 1]
            n = int(below.sum())
            if not 2 * n > sx * sy:
                ii, jj = np.nonzero(below)
                pts = np.stack([x + ii + 0.5, y + jj + 0.5], axis=1)
                assert in_hull_lp(pts, np.array([x + sx / 2, y + sy / 2])), "unsupported"
        self.occ[x : x + sx, y : y + sy, z : z + sz] = True


def reorient_space_record(seed: int, preference=(0.5, 0.5), k: int = 3) -> dict:
    """A validated grid record: one reorient-space episode on a k-buffer env."""
    from step_sim.packing import PackingEnv, validate_record
    from step_sim.packing.baselines import ReorientSpacePolicy

    env = PackingEnv(buffer_size=k)
    obs, _ = env.reset(seed=seed)
    pol = ReorientSpacePolicy()
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        done = term or trunc
    rec = env.record("reorient-space", list(preference))
    validate_record(rec)
    return rec


def edited(rec: dict, edit) -> dict:
    """A deep copy of ``rec`` with ``edit`` applied to it."""
    import copy

    r = copy.deepcopy(rec)
    edit(r)
    return r


def play_random(env, seed: int, policy_seed: int = 0):
    """Reset ``env`` with ``seed`` and play the random policy (``policy_seed``) to the
    episode's end; returns the last observation."""
    from step_sim.packing.baselines import RandomPolicy

    obs, _ = env.reset(seed=seed)
    pol = RandomPolicy()
    pol.reset(np.random.default_rng(policy_seed))
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        done = term or trunc
    return obs

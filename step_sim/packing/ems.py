"""Empty maximal spaces (EMS) from a height map, vectorized over levels and row pairs.

With items placed from above, the free space is everything over the height map. A box
[x1, x2) x [y1, y2) x [z1, H) is an EMS iff every cell of its rectangle has height <= z1
(empty), the rectangle is maximal among such rectangles (no extension in x or y), and some
cell has height exactly z1 (no extension downward). So for every distinct height level z1
we take the maximal all-free rectangles of the mask ``h <= z1`` that touch a cell at z1.

Algorithm per level, all levels at once: ``free[x1, x2, y]`` says rows x1..x2-1 are all
free in column y; its maximal runs along y are the y-maximal rectangles for that row
pair; a run is x-maximal iff neither row pair (x1-1, x2) nor (x1, x2+1) is free on it.
"""

from __future__ import annotations

import numpy as np

from step_sim.packing._kernels import HAVE_NUMBA, ems_kernel


def compute_ems(heightmap: np.ndarray, height: int) -> np.ndarray:
    """All EMS as an (n, 6) int32 array x1,y1,z1,x2,y2,z2, sorted by (z1, y1, x1, x2, y2).

    Uses the compiled kernel when numba is installed, else :func:`compute_ems_numpy`.
    """
    if HAVE_NUMBA:
        return ems_kernel(np.ascontiguousarray(heightmap, dtype=np.int32), int(height))
    return compute_ems_numpy(heightmap, height)


def compute_ems_numpy(heightmap: np.ndarray, height: int) -> np.ndarray:
    """:func:`compute_ems` in numpy. A level's EMS depend only on which cells are below, at, or above it, so they are
    memoized by that 3-valued pattern: a placement changes few levels, and only those are
    recomputed.
    """
    h = np.asarray(heightmap)
    levels = np.unique(h)
    levels = levels[levels < height].tolist()
    if not levels:
        return np.zeros((0, 6), dtype=np.int32)
    keys = [(z, height, h.shape, np.clip(h, z - 1, z + 1).tobytes()) for z in levels]
    missing = [z for z, k in zip(levels, keys, strict=True) if k not in _LEVEL_CACHE]
    if len(_LEVEL_CACHE) + len(missing) > _LEVEL_CACHE_MAX:
        _LEVEL_CACHE.clear()  # bounded memory; then every level of this call is missing
        missing = list(levels)
    if missing:
        fresh = _levels_ems(h, np.array(missing, dtype=h.dtype), height)
        for z in missing:
            _LEVEL_CACHE[keys[levels.index(z)]] = fresh[fresh[:, 2] == z]
    # levels ascend and each level's block is sorted (y1, x1, x2, y2): concatenation is sorted
    return np.concatenate([_LEVEL_CACHE[k] for k in keys])


_LEVEL_CACHE: dict[tuple, np.ndarray] = {}
_LEVEL_CACHE_MAX = 1 << 15


def _levels_ems(h: np.ndarray, levels: np.ndarray, height: int) -> np.ndarray:
    """EMS of the given levels, by brute vectorization (see module docstring)."""
    L, W = h.shape
    nl = levels.size
    lv = levels[:, None, None]
    blocked = (h[None] > lv).astype(np.int32)  # (nl, L, W)
    q = np.zeros((nl, L + 1, W), dtype=np.int32)
    np.cumsum(blocked, axis=1, out=q[:, 1:])
    # free[l, x1, x2, y]: rows x1..x2-1 all free in column y (needs x2 > x1)
    free = (q[:, None, :, :] - q[:, :L, None, :]) == 0
    free &= _upper(L)[None, :, :, None]
    # prefix counts of free columns along y, to test "free on [y1, y2)" in O(1)
    cf = np.zeros((nl, L, L + 1, W + 1), dtype=np.int32)
    np.cumsum(free, axis=3, out=cf[..., 1:])
    pad = np.zeros((nl, L, L + 1, 1), dtype=bool)
    prev = np.concatenate([pad, free[..., :-1]], axis=3)
    nxt = np.concatenate([free[..., 1:], pad], axis=3)
    li, x1, x2, y1 = np.nonzero(free & ~prev)
    y2 = np.nonzero(free & ~nxt)[3] + 1  # runs come out in the same order as their starts
    n = y2 - y1
    left = x1 > 0
    ext_l = np.zeros_like(left)
    ext_l[left] = (
        cf[li[left], x1[left] - 1, x2[left], y2[left]]
        - cf[li[left], x1[left] - 1, x2[left], y1[left]]
    ) == n[left]
    right = x2 < L
    ext_r = np.zeros_like(right)
    ext_r[right] = (
        cf[li[right], x1[right], x2[right] + 1, y2[right]]
        - cf[li[right], x1[right], x2[right] + 1, y1[right]]
    ) == n[right]
    keep = ~(ext_l | ext_r)
    li, x1, x2, y1, y2 = li[keep], x1[keep], x2[keep], y1[keep], y2[keep]
    # touch: the rectangle holds a cell exactly at its level (else it extends downward)
    at = (h[None] == lv).astype(np.int32)
    p = np.zeros((nl, L + 1, W + 1), dtype=np.int32)
    p[:, 1:, 1:] = at.cumsum(1).cumsum(2)
    touch = (p[li, x2, y2] - p[li, x1, y2] - p[li, x2, y1] + p[li, x1, y1]) > 0
    li, x1, x2, y1, y2 = li[touch], x1[touch], x2[touch], y1[touch], y2[touch]
    z1 = levels[li]
    out = np.stack([x1, y1, z1, x2, y2, np.full_like(x1, height)], axis=1).astype(np.int32)
    order = np.lexsort((out[:, 4], out[:, 3], out[:, 0], out[:, 1], out[:, 2]))
    return out[order]


_UPPER: dict[int, np.ndarray] = {}


def _upper(L: int) -> np.ndarray:
    """(L, L+1) mask of row pairs with x2 > x1."""
    m = _UPPER.get(L)
    if m is None:
        m = np.arange(L + 1)[None, :] > np.arange(L)[:, None]
        _UPPER[L] = m
    return m

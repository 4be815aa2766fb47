"""Compiled kernels of the linear (CEM-tuned) placement: afterstate features and the scan.

:func:`candidate_features` describes the bin as it would be after one placement, in the
order of :data:`FEATURES`; :func:`linear_scan` scores every stable front-left-bottom
position of each footprint row by ``weights . features`` and keeps the lowest.
Without numba the same functions run as plain Python (slow, identical results).
"""

from __future__ import annotations

import numpy as np

from step_sim.jit import njit
from step_sim.packing._kernels import _centre_supported, side_contact

FEATURES: tuple[str, ...] = (
    "hollow",  # cells left empty under the item's footprint
    "side_contact",  # item side cells touching a wall or a neighbouring column
    "bottom",  # z of the item's bottom
    "top",  # z of the item's top
    "x",  # front-left-bottom x
    "y",  # front-left-bottom y
    "bumpiness",  # sum of |height step| between neighbouring columns, after placement
    "max_height",  # tallest column after placement
    "trenches",  # one-cell-wide gaps left beside the item, below its top
    "footprint",  # sx * sy (which rotation / face lies flat)
    "above_lowest",  # bottom minus the lowest column of the bin before placement
    "height_squares",  # sum of squared column heights after placement, / 10
    "plateaus",  # connected regions of equal height after placement
    "room_5",  # lowest top of any 5 x 5 window after placement
    "room_4",  # ... of any 4 x 4 window
    "room_3",  # ... of any 3 x 3 window
    "fits",  # item sizes in 1..5 whose top face still has room after placement (of 125)
)
"""Feature names, in kernel order (the weights file names them, so the order is checked)."""
N_FEATURES = len(FEATURES)


@njit(cache=True)
def _plateaus(g, seen, stack) -> int:
    L, W = g.shape
    seen[:, :] = False
    comps = 0
    for i in range(L):
        for j in range(W):
            if seen[i, j]:
                continue
            comps += 1
            seen[i, j] = True
            n = 1
            stack[0] = i * W + j
            while n > 0:
                n -= 1
                a, b = stack[n] // W, stack[n] % W
                v = g[a, b]
                for da, db in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                    p, q = a + da, b + db
                    if 0 <= p < L and 0 <= q < W and not seen[p, q] and g[p, q] == v:
                        seen[p, q] = True
                        stack[n] = p * W + q
                        n += 1
    return comps


ROOM_SIDES = (5, 4, 3)
"""Window sides of the ``room_*`` features (capped at the bin's side)."""
FIT_DIMS = 5
"""Item dims 1..FIT_DIMS the ``fits`` feature counts (the env's default item range); also
the largest window side the tables hold."""
_NO_WINDOW = 1 << 30
"""Lowest window maximum of a window shape that fits nowhere in the bin."""


@njit(cache=True)
def window_maxima(h):
    """(K, K, L, W), K = :data:`FIT_DIMS`: at [a - 1, b - 1, i, j] the maximum of ``h`` over
    the a x b window whose low corner is (i, j), for i <= L - a and j <= W - b (zero
    elsewhere). Separable: a column pass, then a row pass over its result."""
    L, W = h.shape
    K = FIT_DIMS
    out = np.zeros((K, K, L, W), dtype=h.dtype)
    col = np.empty((L, W), dtype=h.dtype)  # max over rows i .. i + a - 1, per column
    for a in range(1, min(K, L) + 1):
        for i in range(L - a + 1):
            for j in range(W):
                m = h[i, j]
                for r in range(i + 1, i + a):
                    m = max(m, h[r, j])
                col[i, j] = m
        for b in range(1, min(K, W) + 1):
            for i in range(L - a + 1):
                for j in range(W - b + 1):
                    m = col[i, j]
                    for c in range(j + 1, j + b):
                        m = max(m, col[i, c])
                    out[a - 1, b - 1, i, j] = m
    return out


@njit(cache=True)
def _lowest_maxima(tables, x, y, sx, sy, top, low) -> None:
    """``low[a - 1, b - 1]``: the lowest a x b window maximum once the footprint [x, x+sx) x
    [y, y+sy) rises to ``top`` (a window over the footprint peaks at least at ``top``, above
    every cell it covers); :data:`_NO_WINDOW` where no a x b window fits the bin. ``tables``
    is :func:`window_maxima` of the bin before the placement."""
    K, L, W = tables.shape[0], tables.shape[2], tables.shape[3]
    for a in range(1, K + 1):
        for b in range(1, K + 1):
            lo = _NO_WINDOW
            for i in range(L - a + 1):
                for j in range(W - b + 1):
                    m = tables[a - 1, b - 1, i, j]
                    if i < x + sx and x < i + a and j < y + sy and y < j + b:
                        m = max(m, top)
                    lo = min(lo, m)
            low[a - 1, b - 1] = lo


@njit(cache=True)
def _fits(low, height) -> int:
    """Item sizes (l, w, h), each in 1..K, whose top face has a window low enough in either
    rotation (the support rule ignored): how many next items would still fit."""
    K = low.shape[0]
    n = 0
    for a in range(K):
        for b in range(K):
            room = height - min(low[a, b], low[b, a])
            n += max(0, min(K, room))
    return n


@njit(cache=True)
def candidate_features(h, hmin, tables, x, y, z, sx, sy, sz, height, f, g, seen, stack, low):
    """Fill ``f`` with the features of placing an sx x sy x sz box at (x, y, z) on ``h`` in a
    bin ``height`` cells tall; ``tables`` is :func:`window_maxima` of ``h``; ``g``, ``seen``,
    ``stack``, ``low`` are scratch arrays shaped like ``h``, ``h``, ``h.size`` and
    (K, K)."""
    L, W = h.shape
    top = z + sz
    g[:, :] = h
    wsum = 0
    for i in range(x, x + sx):
        for j in range(y, y + sy):
            wsum += h[i, j]
            g[i, j] = top
    trench = 0
    for j in range(y, y + sy):
        if x >= 1 and h[x - 1, j] < top and (x == 1 or h[x - 2, j] >= top):
            trench += 1
        if x + sx < L and h[x + sx, j] < top and (x + sx == L - 1 or h[x + sx + 1, j] >= top):
            trench += 1
    for i in range(x, x + sx):
        if y >= 1 and h[i, y - 1] < top and (y == 1 or h[i, y - 2] >= top):
            trench += 1
        if y + sy < W and h[i, y + sy] < top and (y + sy == W - 1 or h[i, y + sy + 1] >= top):
            trench += 1
    bump = 0
    tallest = 0
    squares = 0
    for i in range(L):
        for j in range(W):
            a = g[i, j]
            tallest = max(tallest, a)
            squares += a * a
            if i + 1 < L:
                bump += abs(a - g[i + 1, j])
            if j + 1 < W:
                bump += abs(a - g[i, j + 1])
    f[0] = z * sx * sy - wsum
    f[1] = side_contact(h, x, y, z, sx, sy, sz)
    f[2] = z
    f[3] = top
    f[4] = x
    f[5] = y
    f[6] = bump
    f[7] = tallest
    f[8] = trench
    f[9] = sx * sy
    f[10] = z - hmin
    f[11] = squares / 10.0
    f[12] = _plateaus(g, seen, stack)
    _lowest_maxima(tables, x, y, sx, sy, top, low)
    for q in range(3):
        k = min(ROOM_SIDES[q], L, W)
        f[13 + q] = low[k - 1, k - 1]
    f[16] = _fits(low, height)


@njit(cache=True)
def linear_scan(h, height, fx, fy, fz, weights):
    """Best stable position per footprint row under ``weights``: (score, x, y, z) arrays;
    score +inf where the row fits nowhere. Same candidates and support rule as the
    heuristic module's kernel; ties keep the first position in (x, y) order."""
    L, W = h.shape
    m = fx.size
    score = np.full(m, np.inf)
    bx = np.full(m, -1, dtype=np.int64)
    by = np.full(m, -1, dtype=np.int64)
    bz = np.full(m, -1, dtype=np.int64)
    f = np.zeros(weights.size)
    g = np.empty_like(h)
    seen = np.zeros(h.shape, dtype=np.bool_)
    stack = np.empty(h.size, dtype=np.int64)
    low = np.empty((FIT_DIMS, FIT_DIMS), dtype=h.dtype)
    hmin = h.min()
    tables = window_maxima(h)
    for r in range(m):
        sx, sy, sz = fx[r], fy[r], fz[r]
        if sx > L or sy > W or sz > height:
            continue
        for x in range(L - sx + 1):
            for y in range(W - sy + 1):
                z = 0
                c = 0
                for i in range(x, x + sx):
                    for j in range(y, y + sy):
                        v = h[i, j]
                        if v > z:
                            z, c = v, 1
                        elif v == z:
                            c += 1
                if z + sz > height:
                    continue
                if not (z == 0 or 2 * c > sx * sy or _centre_supported(h, x, y, sx, sy, z)):
                    continue
                candidate_features(
                    h, hmin, tables, x, y, z, sx, sy, sz, height, f, g, seen, stack, low
                )
                s = 0.0
                for k in range(f.size):
                    s += weights[k] * f[k]
                if s < score[r]:
                    score[r] = s
                    bx[r], by[r], bz[r] = x, y, z
    return score, bx, by, bz


KEY_SCALE = 1e6
"""Score-to-key factor of a proposal (keys are integers, scores floats of order 1-1000)."""

OBJECTIVE_FACES = {"top-face-space": 1, "reorient-space": 3, "reorient-time": 3}
"""The buffer-1 rules an episode loop plays, by how many of the principal faces (top, front,
left, in that order: :data:`step_sim.packing.faces.PRINCIPAL_FACES`) they choose among."""

TIMED_OBJECTIVES = frozenset({"reorient-time"})
"""The rules that choose the least time cost first (the space score breaks ties); the others
give every principal face cost 0."""


@njit(cache=True)
def packed_volume(items, costs, height, weights, shape, n_faces) -> int:
    """Volume a buffer-1 episode packs under a rule over the first ``n_faces`` principal
    faces (1: top-face-space, 3: reorient-space and reorient-time). Each face's placed size
    goes to its best position over both in-plane rotations (the unrotated one on ties); the
    faces compare by time cost (``costs`` (n, 3): the least cost of the faces that place
    each principal size, all 0 for a space rule), then as the baselines' space score does:
    by rounded key, larger footprint, lower height, lower face index. The episode ends at the
    first item that fits nowhere. ``items`` (n, 3) dims; ``shape`` (L, W) of the bin.
    Returns -1 if every item fitted (the stream was too short to end the episode)."""
    h = np.zeros((shape[0], shape[1]), dtype=np.int64)
    fx = np.empty(2 * n_faces, dtype=np.int64)
    fy = np.empty(2 * n_faces, dtype=np.int64)
    fz = np.empty(2 * n_faces, dtype=np.int64)
    volume = 0
    for t in range(items.shape[0]):
        a, b, c = items[t, 0], items[t, 1], items[t, 2]
        for f in range(n_faces):  # placed sizes: top (l, w, h), front (l, h, w), left (w, h, l)
            u, v, w = (a, b, c) if f == 0 else ((a, c, b) if f == 1 else (b, c, a))
            fx[2 * f], fy[2 * f], fz[2 * f] = u, v, w
            fx[2 * f + 1], fy[2 * f + 1], fz[2 * f + 1] = v, u, w
        s, bx, by, bz = linear_scan(h, height, fx, fy, fz, weights)
        r = -1
        best_cost, best_key, best_area, best_sz = 0.0, 0, 0, 0
        for f in range(n_faces):
            q = 2 * f + 1 if s[2 * f + 1] < s[2 * f] else 2 * f
            if not np.isfinite(s[q]):
                continue
            cost, key, area, sz = costs[t, f], round(s[q] * KEY_SCALE), fx[q] * fy[q], fz[q]
            if r < 0 or (cost, key, -area, sz) < (best_cost, best_key, -best_area, best_sz):
                r, best_cost, best_key, best_area, best_sz = q, cost, key, area, sz
        if r < 0:
            return volume
        for i in range(bx[r], bx[r] + fx[r]):
            for j in range(by[r], by[r] + fy[r]):
                h[i, j] = bz[r] + fz[r]
        volume += a * b * c
    return -1

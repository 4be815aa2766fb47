"""Compiled (numba) kernels for the per-step hot paths: EMS and the placement scan.

Optional: when numba is not importable, ``HAVE_NUMBA`` is False and the numpy versions in
:mod:`step_sim.packing.ems` and :mod:`step_sim.packing.placement` are used; both paths
give identical results (tested against each other and against the brute-force reference).
Why numba: at buffer 5 a decision needs EMS plus ~15 distinct placement scans; in numpy
those are ~80 small array calls whose per-call overhead dominates (about 1,000
decisions/s); the compiled loops are measured by ``step-sim bench packing``.
"""

from __future__ import annotations

import numpy as np

from step_sim.jit import HAVE_NUMBA, njit  # noqa: F401  (HAVE_NUMBA: re-exported)

NONE = np.iinfo(np.int64).max
"""The key of a size no proposal exists for (int64 max: it sorts after every real key);
public as ``step_sim.packing.placement.NO_PROPOSAL``."""


@njit(cache=True)
def ems_kernel(h, height):
    """EMS of height map ``h`` (see ems.py for the definition), sorted (z1, y1, x1, x2, y2)."""
    L, W = h.shape
    present = np.zeros(height, dtype=np.bool_)
    for i in range(L):
        for j in range(W):
            if h[i, j] < height:
                present[h[i, j]] = True
    cap = 256
    out = np.empty((cap, 6), dtype=np.int32)
    n = 0
    free = np.empty(W, dtype=np.bool_)
    touch = np.empty(W, dtype=np.bool_)
    for z in range(height):
        if not present[z]:
            continue
        for x1 in range(L):
            free[:] = True
            touch[:] = False
            for x2 in range(x1 + 1, L + 1):
                row = x2 - 1
                anyfree = False
                for y in range(W):
                    v = h[row, y]
                    free[y] = free[y] and v <= z
                    touch[y] = touch[y] or v == z
                    anyfree = anyfree or free[y]
                if not anyfree:
                    break
                y = 0
                while y < W:
                    if not free[y]:
                        y += 1
                        continue
                    y1 = y
                    t = False
                    while y < W and free[y]:
                        t = t or touch[y]
                        y += 1
                    y2 = y
                    if not t:
                        continue
                    ext = False
                    if x1 > 0:
                        ext = True
                        for yy in range(y1, y2):
                            if h[x1 - 1, yy] > z:
                                ext = False
                                break
                    if not ext and x2 < L:
                        ext = True
                        for yy in range(y1, y2):
                            if h[x2, yy] > z:
                                ext = False
                                break
                    if ext:
                        continue
                    if n == cap:
                        bigger = np.empty((2 * cap, 6), dtype=np.int32)
                        bigger[:n] = out[:n]
                        out = bigger
                        cap *= 2
                    out[n, 0] = x1
                    out[n, 1] = y1
                    out[n, 2] = z
                    out[n, 3] = x2
                    out[n, 4] = y2
                    out[n, 5] = height
                    n += 1
    out = out[:n]
    key = np.empty(n, dtype=np.int64)
    for i in range(n):
        key = key  # keep numba's type inference simple
        key[i] = (
            ((out[i, 2] * (W + 1) + out[i, 1]) * (L + 1) + out[i, 0]) * (L + 1) + out[i, 3]
        ) * (W + 1) + out[i, 4]
    return out[np.argsort(key)]


@njit(cache=True)
def _cross(ox, oy, ax, ay, bx, by):
    return (ax - ox) * (by - oy) - (ay - oy) * (bx - ox)


@njit(cache=True)
def hull_contains(px, py, qx, qy):
    """Is (qx, qy) in the closed convex hull of the points (px, py)? Exact, integers.

    Caratheodory in the plane: inside the hull iff equal to a point, on a segment between
    two points, or inside a triangle of three.
    """
    n = px.size
    for i in range(n):
        if px[i] == qx and py[i] == qy:
            return True
    for i in range(n):
        for j in range(i + 1, n):
            if _cross(px[i], py[i], px[j], py[j], qx, qy) == 0:
                if min(px[i], px[j]) <= qx <= max(px[i], px[j]) and min(py[i], py[j]) <= qy <= max(
                    py[i], py[j]
                ):
                    return True
    for i in range(n):
        for j in range(i + 1, n):
            for k in range(j + 1, n):
                d1 = _cross(px[i], py[i], px[j], py[j], qx, qy)
                d2 = _cross(px[j], py[j], px[k], py[k], qx, qy)
                d3 = _cross(px[k], py[k], px[i], py[i], qx, qy)
                if (d1 >= 0 and d2 >= 0 and d3 >= 0) or (d1 <= 0 and d2 <= 0 and d3 <= 0):
                    if _cross(px[i], py[i], px[j], py[j], px[k], py[k]) != 0:
                        return True
    return False


@njit(cache=True)
def _centre_supported(h, x, y, sx, sy, z):
    px = np.empty(sx * sy, dtype=np.int64)
    py = np.empty(sx * sy, dtype=np.int64)
    m = 0
    for i in range(sx):
        for j in range(sy):
            if h[x + i, y + j] == z:
                px[m] = 2 * i + 1
                py[m] = 2 * j + 1
                m += 1
    return hull_contains(px[:m], py[:m], sx, sy)


@njit(cache=True)
def side_contact(h, x, y, z, sx, sy, sz):
    """Side area (cells) the box [x, x+sx) x [y, y+sy) x [z, z+sz) shares with walls and
    with the columns around it (a neighbour column of height g covers min(g, z+sz) - z)."""
    L, W = h.shape
    top = z + sz
    total = 0
    for j in range(y, y + sy):
        total += sz if x == 0 else max(0, min(h[x - 1, j], top) - z)
        total += sz if x + sx == L else max(0, min(h[x + sx, j], top) - z)
    for i in range(x, x + sx):
        total += sz if y == 0 else max(0, min(h[i, y - 1], top) - z)
        total += sz if y + sy == W else max(0, min(h[i, y + sy], top) - z)
    return total


@njit(cache=True)
def contact_key(h, x, y, z, sx, sy, sz, wsum, height):
    """Score of the contact module: (hollow cells under the box, -side contact, z, x, y)."""
    L, W = h.shape
    waste = z * sx * sy - wsum
    smax = 2 * (L + W) * height + 1
    side = side_contact(h, x, y, z, sx, sy, sz)
    return (((waste * smax + (smax - 1 - side)) * height + z) * L + x) * W + y


@njit(cache=True)
def place_kernel(h, height, fx, fy, fz, mode=0):
    """Best stable position per footprint row; key NONE if none fits.

    mode 0 (heuristic): lowest key = z * L * W + x * W + y, i.e. (z, x, y).
    mode 1 (contact): lowest :func:`contact_key`.
    Returns (key, x, y, z) arrays.
    """
    L, W = h.shape
    m = fx.size
    dx = 1
    dy = 1
    for r in range(m):
        if fx[r] <= L and fy[r] <= W:
            dx = max(dx, fx[r])
            dy = max(dy, fy[r])
    # separable window (max, count-at-max), as BinState.footprint_stats
    rm = np.empty((dx, L, W), dtype=np.int64)
    rc = np.empty((dx, L, W), dtype=np.int64)
    for x in range(L):
        for y in range(W):
            rm[0, x, y] = h[x, y]
            rc[0, x, y] = 1
    for k in range(1, dx):
        for x in range(L - k):
            for y in range(W):
                a = rm[k - 1, x, y]
                b = h[x + k, y]
                if b > a:
                    rm[k, x, y] = b
                    rc[k, x, y] = 1
                elif b == a:
                    rm[k, x, y] = a
                    rc[k, x, y] = rc[k - 1, x, y] + 1
                else:
                    rm[k, x, y] = a
                    rc[k, x, y] = rc[k - 1, x, y]
    mm = np.empty((dx, dy, L, W), dtype=np.int64)
    mc = np.empty((dx, dy, L, W), dtype=np.int64)
    for a in range(dx):
        for x in range(L - a):
            for y in range(W):
                mm[a, 0, x, y] = rm[a, x, y]
                mc[a, 0, x, y] = rc[a, x, y]
        for k in range(1, dy):
            for x in range(L - a):
                for y in range(W - k):
                    p = mm[a, k - 1, x, y]
                    q = rm[a, x, y + k]
                    if q > p:
                        mm[a, k, x, y] = q
                        mc[a, k, x, y] = rc[a, x, y + k]
                    elif q == p:
                        mm[a, k, x, y] = p
                        mc[a, k, x, y] = mc[a, k - 1, x, y] + rc[a, x, y + k]
                    else:
                        mm[a, k, x, y] = p
                        mc[a, k, x, y] = mc[a, k - 1, x, y]
    keys = np.full(m, NONE, dtype=np.int64)
    bx = np.zeros(m, dtype=np.int64)
    by = np.zeros(m, dtype=np.int64)
    bz = np.zeros(m, dtype=np.int64)
    # 2-D prefix sums of the height map: window sums for the contact score
    ps = np.zeros((L + 1, W + 1), dtype=np.int64)
    for x in range(L):
        for y in range(W):
            ps[x + 1, y + 1] = h[x, y] + ps[x, y + 1] + ps[x + 1, y] - ps[x, y]
    for r in range(m):
        sx, sy, sz = fx[r], fy[r], fz[r]
        if sx > L or sy > W or sz > height:
            continue
        area = sx * sy
        best = NONE
        for x in range(L - sx + 1):
            for y in range(W - sy + 1):
                z = mm[sx - 1, sy - 1, x, y]
                if z + sz > height:
                    continue
                if mode == 0:
                    key = z * L * W + x * W + y
                else:
                    wsum = ps[x + sx, y + sy] - ps[x, y + sy] - ps[x + sx, y] + ps[x, y]
                    key = contact_key(h, x, y, z, sx, sy, sz, wsum, height)
                if key >= best:
                    continue
                c = mc[sx - 1, sy - 1, x, y]
                if z == 0 or 2 * c > area or _centre_supported(h, x, y, sx, sy, z):
                    best = key
                    bx[r], by[r], bz[r] = x, y, z
        keys[r] = best
    return keys, bx, by, bz


@njit(cache=True)
def propose_rows_kernel(h, height, sizes, mode=0):
    """Per size: the better rotation's row sx,sy,sz,x,y,z,rotated and its key.

    Returns (U + 1) rows: the last is a zero row with key NONE (for empty buffer slots).
    A size that fits nowhere keeps its unrotated size, position -1 and key NONE.
    """
    u = sizes.shape[0]
    fx = np.empty(2 * u, dtype=np.int64)
    fy = np.empty(2 * u, dtype=np.int64)
    fz = np.empty(2 * u, dtype=np.int64)
    for i in range(u):
        fx[i], fy[i], fz[i] = sizes[i, 0], sizes[i, 1], sizes[i, 2]
        fx[u + i], fy[u + i], fz[u + i] = sizes[i, 1], sizes[i, 0], sizes[i, 2]
    best, bx, by, bz = place_kernel(h, height, fx, fy, fz, mode)
    rows = np.zeros((u + 1, 7), dtype=np.int64)
    keys = np.full(u + 1, NONE, dtype=np.int64)
    for i in range(u):
        r = u + i if best[u + i] < best[i] else i
        if best[r] == NONE:
            rows[i, 0], rows[i, 1], rows[i, 2] = sizes[i, 0], sizes[i, 1], sizes[i, 2]
            rows[i, 3] = rows[i, 4] = rows[i, 5] = -1
        else:
            rows[i, 0], rows[i, 1], rows[i, 2] = fx[r], fy[r], fz[r]
            rows[i, 3], rows[i, 4], rows[i, 5] = bx[r], by[r], bz[r]
            rows[i, 6] = 1 if r >= u else 0
            keys[i] = best[r]
    return rows, keys

"""The support (static stability) rule, exact in integer arithmetic.

An item placed with its bottom at height z > 0 is stable iff the cells under its footprint
whose height equals z ("supporting cells") cover more than half of the footprint, or the
footprint centre lies in the convex hull of the supporting cells' centres (on the segment
between them for two cells, on the point for one). At z == 0 the floor supports it.

Coordinates are doubled so every cell centre (i + 1/2) and footprint centre (x + sx/2) is
an integer and the hull test has no rounding.
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np


class SupportCase(StrEnum):
    """Which part of the rule holds an item up (the first that applies, in this order)."""

    FLOOR = "floor"
    """Bottom at z = 0."""
    FULL = "full"
    """Every cell under the footprint supports it."""
    MAJORITY = "majority"
    """More than half of the footprint's cells support it."""
    HULL = "hull"
    """Only the footprint centre over the supporting cells' convex hull."""
    UNSTABLE = "unstable"
    """None: the rule rejects the placement."""


def _cross(o, a, b) -> int:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def _hull(points: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """Convex hull, counter-clockwise, collinear points dropped (Andrew's monotone chain)."""
    pts = sorted(set(points))
    if len(pts) <= 2:
        return pts
    lower: list[tuple[int, int]] = []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    upper: list[tuple[int, int]] = []
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]


def point_in_hull(points: list[tuple[int, int]], p: tuple[int, int]) -> bool:
    """True iff ``p`` lies in the closed convex hull of ``points`` (integer coordinates)."""
    hull = _hull(points)
    if not hull:
        return False
    if len(hull) == 1:
        return hull[0] == p
    if len(hull) == 2:
        a, b = hull
        if _cross(a, b, p) != 0:
            return False
        return min(a[0], b[0]) <= p[0] <= max(a[0], b[0]) and min(a[1], b[1]) <= p[1] <= max(
            a[1], b[1]
        )
    n = len(hull)
    return all(_cross(hull[i], hull[(i + 1) % n], p) >= 0 for i in range(n))


def centre_supported(window: np.ndarray, z: int, size_xy: tuple[int, int]) -> bool:
    """Hull part of the rule: is the footprint centre over the supporting cells' hull?

    ``window`` is the (sx, sy) height-map block under the footprint (local coordinates).
    Results are memoized by the pattern of supporting cells, which recurs from step to step.
    """
    pattern = window == z
    key = (size_xy[0], size_xy[1], pattern.tobytes())
    hit = _HULL_CACHE.get(key)
    if hit is None:
        ii, jj = np.nonzero(pattern)
        pts = [(2 * int(i) + 1, 2 * int(j) + 1) for i, j in zip(ii, jj, strict=True)]
        hit = point_in_hull(pts, (size_xy[0], size_xy[1]))
        if len(_HULL_CACHE) >= _HULL_CACHE_MAX:
            _HULL_CACHE.clear()
        _HULL_CACHE[key] = hit
    return hit


_HULL_CACHE: dict[tuple[int, int, bytes], bool] = {}
_HULL_CACHE_MAX = 1 << 16


def is_stable(heightmap: np.ndarray, size, position) -> bool:
    """Support rule for an item of ``size`` with front-left-bottom cell ``position``.

    Assumes the item rests on the surface (z equals the window maximum); callers check
    overlap separately.
    """
    sx, sy, _ = size
    x, y, z = position
    if z == 0:
        return True
    window = heightmap[x : x + sx, y : y + sy]
    if 2 * int(np.count_nonzero(window == z)) > sx * sy:
        return True
    return centre_supported(window, z, (sx, sy))


def support_case(heightmap: np.ndarray, size, position) -> SupportCase:
    """The :class:`SupportCase` of a placement (same assumptions as :func:`is_stable`)."""
    sx, sy, _ = size
    x, y, z = position
    if z == 0:
        return SupportCase.FLOOR
    window = heightmap[x : x + sx, y : y + sy]
    on = int(np.count_nonzero(window == z))
    if on == sx * sy:
        return SupportCase.FULL
    if 2 * on > sx * sy:
        return SupportCase.MAJORITY
    return SupportCase.HULL if centre_supported(window, z, (sx, sy)) else SupportCase.UNSTABLE

"""Placement modules: where (and with which in-plane rotation) an item of a given size goes.

:class:`HeuristicPlacement` scans every front-left-bottom position (a superset of the EMS
corners: in a height-map bin every EMS corner is such a position) with the item resting on
the surface, keeps those in the bin that satisfy the support rule, and picks the lowest
score, lexicographically:

    (z, footprint cells not touching the surface below, x, y)

i.e. lowest placement first, then the most contact area with what it rests on (fewest
holes left under it), then deepest-bottom-left (smallest x, then y). Both in-plane
rotations are tried; the lower score wins, the unrotated one on ties. Deterministic.

The scan is vectorized over positions with the bin's cached footprint statistics; only
positions whose support hinges on the convex-hull clause are checked one by one, and only
while they could still beat the best position supported by the area clause.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from step_sim.packing.bin import BinState
from step_sim.packing.support import centre_supported

_NONE = np.iinfo(np.int64).max


@dataclass(frozen=True)
class Proposal:
    """A proposed placement for one placed size."""

    position: tuple[int, int, int]
    """Front-left-bottom cell (x, y, z)."""
    rotated: bool
    """True if the size was rotated 90 degrees in-plane (sx and sy swapped)."""
    size: tuple[int, int, int]
    """Placed size after the rotation."""
    key: tuple[int, ...] = field(default=(), compare=False)
    """The module's score for this proposal (lower is better), for tie-breaking."""


class PlacementModule(Protocol):
    name: str

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        """Best position for ``size`` over both in-plane rotations; None if nothing fits."""
        ...


class HeuristicPlacement:
    """Lowest, best-supported, deepest-bottom-left position (see module docstring)."""

    name = "heuristic"

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        sx, sy, sz = size
        best = self._best(bin, (sx, sy, sz))
        if sx != sy:
            alt = self._best(bin, (sy, sx, sz))
            if alt is not None and (best is None or alt[0] < best[0]):
                return _proposal(bin, alt, (sy, sx, sz), True)
        return None if best is None else _proposal(bin, best, (sx, sy, sz), False)

    @staticmethod
    def _best(bin: BinState, size: tuple[int, int, int]) -> tuple[int, int, int] | None:
        """(key, x, y) of the best stable position, or None."""
        sx, sy, sz = size
        L, W, H = bin.size
        if sx > L or sy > W or sz > H:
            return None
        M, C = bin.footprint_stats(sx, sy)
        z, c = M[sx - 1, sy - 1].ravel(), C[sx - 1, sy - 1].ravel()
        area = sx * sy
        ok = z + sz <= H
        sure = ok & ((z == 0) | (2 * c > area))
        key = (z.astype(np.int64) * (area + 1) + (area - c)) * (L * W) + np.arange(L * W)
        ks = np.where(sure, key, _NONE)
        i = int(ks.argmin())
        best = int(ks[i])
        maybe = np.flatnonzero(ok & ~sure & (key < best))
        if maybe.size:
            h = bin.heightmap
            for j in maybe[np.argsort(key[maybe])]:
                x, y = divmod(int(j), W)
                zj = int(z[j])
                if centre_supported(h[x : x + sx, y : y + sy], zj, (sx, sy)):
                    return int(key[j]), x, y
        if best == _NONE:
            return None
        return best, *divmod(i, W)


def _proposal(bin: BinState, best: tuple[int, int, int], size, rotated: bool) -> Proposal:
    key, x, y = best
    L, W, _ = bin.size
    z = int(bin.heightmap[x : x + size[0], y : y + size[1]].max())
    return Proposal(position=(x, y, z), rotated=rotated, size=tuple(size), key=(key,))


PLACEMENTS = {"heuristic": HeuristicPlacement}


def make_placement(name: str) -> PlacementModule:
    from step_sim.errors import unknown_name

    if name not in PLACEMENTS:
        raise unknown_name("placement module", name, PLACEMENTS)
    return PLACEMENTS[name]()

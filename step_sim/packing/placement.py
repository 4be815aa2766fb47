"""Placement modules: where (and with which in-plane rotation) an item of a given size goes.

:class:`HeuristicPlacement` scans every front-left-bottom position (a superset of the EMS
corners: in a height-map bin every EMS corner is such a position) with the item resting on
the surface, keeps those inside the bin that satisfy the support rule, and picks the
lowest score, lexicographically ``(z, x, y)``: lowest placement first, then
deepest-bottom-left (smallest x, then smallest y). Both in-plane rotations are tried; the
lower score wins, the unrotated one on ties. Deterministic.

Why this score: on 20 seeded episodes (10x10x10 bin, dims 1..5) it gave the best
top-face-only utilization among the variants tried (support contact area, hollow volume
under the item, resulting top height, x+y+z): 65.1% against 60-64%.

The scan is vectorized over positions and over all asked sizes at once with the bin's
cached footprint statistics; only positions whose support hinges on the convex-hull
clause are checked one by one, and only while they could still beat the best position
supported by the area clause.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from step_sim.errors import unknown_name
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
    key: int = field(default=0, compare=False)
    """The module's score of this proposal (lower is better)."""


class PlacementModule(Protocol):
    name: str

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        """Best position for ``size`` over both in-plane rotations; None if nothing fits."""
        ...


class HeuristicPlacement:
    """Lowest, then deepest-bottom-left position (see module docstring)."""

    name = "heuristic"

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        return self.propose_many(bin, [tuple(size)])[0]

    def propose_many(
        self, bin: BinState, sizes: list[tuple[int, int, int]]
    ) -> list[Proposal | None]:
        """:meth:`propose` for several sizes, vectorized."""
        if not sizes:
            return []
        L, W, H = bin.size
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        n = len(s)
        # rows 0..n-1 unrotated, n..2n-1 rotated
        fx = np.concatenate([s[:, 0], s[:, 1]])
        fy = np.concatenate([s[:, 1], s[:, 0]])
        fz = np.concatenate([s[:, 2], s[:, 2]])
        inside = (fx <= L) & (fy <= W) & (fz <= H)
        M, C = bin.footprint_stats(int(fx[inside].max(initial=1)), int(fy[inside].max(initial=1)))
        ax = np.minimum(fx, M.shape[0]) - 1
        ay = np.minimum(fy, M.shape[1]) - 1
        z = M[ax, ay].reshape(2 * n, L * W)
        c = C[ax, ay].reshape(2 * n, L * W)
        area = (fx * fy)[:, None]
        ok = (z + fz[:, None] <= H) & inside[:, None]
        sure = ok & ((z == 0) | (2 * c > area))
        key = z.astype(np.int64) * (L * W) + np.arange(L * W)
        ks = np.where(sure, key, _NONE)
        arg = ks.argmin(axis=1)
        best = ks[np.arange(2 * n), arg]
        maybe = ok & ~sure & (key < best[:, None])
        if maybe.any():
            h = bin.heightmap
            for r in np.flatnonzero(maybe.any(axis=1)):
                cand = np.flatnonzero(maybe[r])
                sx, sy = int(fx[r]), int(fy[r])
                for j in cand[np.argsort(key[r, cand])]:
                    x, y = divmod(int(j), W)
                    if centre_supported(h[x : x + sx, y : y + sy], int(z[r, j]), (sx, sy)):
                        best[r], arg[r] = key[r, j], j
                        break
        out: list[Proposal | None] = []
        for i in range(n):
            r = n + i if best[n + i] < best[i] else i
            if best[r] == _NONE:
                out.append(None)
                continue
            x, y = divmod(int(arg[r]), W)
            out.append(
                Proposal(
                    position=(x, y, int(z[r, arg[r]])),
                    rotated=r >= n,
                    size=(int(fx[r]), int(fy[r]), int(fz[r])),
                    key=int(best[r]),
                )
            )
        return out


PLACEMENTS = {"heuristic": HeuristicPlacement}


def make_placement(name: str) -> PlacementModule:
    if name not in PLACEMENTS:
        raise unknown_name("placement module", name, PLACEMENTS)
    return PLACEMENTS[name]()

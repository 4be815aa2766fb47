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

from step_sim.packing._kernels import HAVE_NUMBA, propose_rows_kernel
from step_sim.packing._kernels import NONE as NO_PROPOSAL
from step_sim.packing.bin import BinState
from step_sim.packing.support import centre_supported, is_stable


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


def proposals_from_rows(rows: np.ndarray, keys: np.ndarray) -> list[Proposal | None]:
    """``propose_array`` output (rows ``sx,sy,sz,x,y,z,rotated`` and scores) as proposals;
    None where the score is int64 max (fits nowhere)."""
    return [
        None
        if k == NO_PROPOSAL
        else Proposal(
            position=(int(r[3]), int(r[4]), int(r[5])),
            rotated=bool(r[6]),
            size=(int(r[0]), int(r[1]), int(r[2])),
            key=int(k),
        )
        for r, k in zip(rows, keys, strict=True)
    ]


class HeuristicPlacement:
    """Lowest, then deepest-bottom-left position (see module docstring)."""

    name = "heuristic"
    mode = 0  # kernel scoring mode

    def __init__(self, use_kernel: bool = True) -> None:
        self.use_kernel = use_kernel
        """Use the numba kernel when installed (False: the numpy scan, for testing)."""

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        return self.propose_many(bin, [tuple(size)])[0]

    def propose_many(
        self, bin: BinState, sizes: list[tuple[int, int, int]]
    ) -> list[Proposal | None]:
        """:meth:`propose` for several sizes."""
        return proposals_from_rows(*self.propose_array(bin, sizes))

    def propose_array(self, bin: BinState, sizes) -> tuple[np.ndarray, np.ndarray]:
        """Vectorized proposals: rows ``sx,sy,sz,x,y,z,rotated`` (int64) and scores.

        A size that fits nowhere gets its unrotated size, position -1 and score int64 max.
        Uses the compiled kernel when numba is installed.
        """
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        n = len(s)
        rows = np.empty((n, 7), dtype=np.int64)
        if n == 0:
            return rows, np.empty(0, dtype=np.int64)
        if HAVE_NUMBA and self.use_kernel:
            h = np.ascontiguousarray(bin.heightmap, dtype=np.int32)
            rows, keys = propose_rows_kernel(h, bin.size[2], s, self.mode)
            return rows[:n], keys[:n]
        # footprint rows 0..n-1 unrotated, n..2n-1 rotated
        fx = np.concatenate([s[:, 0], s[:, 1]])
        fy = np.concatenate([s[:, 1], s[:, 0]])
        fz = np.concatenate([s[:, 2], s[:, 2]])
        best, bx, by, bz = self._scan(bin, fx, fy, fz)
        rot = best[n:] < best[:n]  # ties keep the unrotated orientation
        r = np.where(rot, np.arange(n) + n, np.arange(n))
        keys = best[r]
        rows[:, 0], rows[:, 1], rows[:, 2] = fx[r], fy[r], fz[r]
        rows[:, 3], rows[:, 4], rows[:, 5] = bx[r], by[r], bz[r]
        rows[:, 6] = rot
        none = keys == NO_PROPOSAL
        if none.any():
            rows[none, :3] = s[none]
            rows[none, 3:6] = -1
            rows[none, 6] = 0
        return rows, keys

    def _scan(self, bin: BinState, fx, fy, fz):
        return self._scan_numpy(bin, fx, fy, fz)

    @staticmethod
    def _scan_numpy(bin: BinState, fx, fy, fz):
        """(key, x, y, z) of the best stable position per footprint row, in numpy."""
        L, W, H = bin.size
        n2 = len(fx)
        inside = (fx <= L) & (fy <= W) & (fz <= H)
        M, C = bin.footprint_stats(int(fx[inside].max(initial=1)), int(fy[inside].max(initial=1)))
        ax = np.minimum(fx, M.shape[0]) - 1
        ay = np.minimum(fy, M.shape[1]) - 1
        z = M[ax, ay].reshape(n2, L * W)
        c = C[ax, ay].reshape(n2, L * W)
        area = (fx * fy)[:, None]
        ok = (z + fz[:, None] <= H) & inside[:, None]
        sure = ok & ((z == 0) | (2 * c > area))
        key = z.astype(np.int64) * (L * W) + np.arange(L * W)
        ks = np.where(sure, key, NO_PROPOSAL)
        arg = ks.argmin(axis=1)
        best = ks[np.arange(n2), arg]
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
        rows = np.arange(n2)
        bx, by = np.divmod(arg, W)
        return best, bx, by, z[rows, arg]


class ContactPlacement(HeuristicPlacement):
    """Fewest hollow cells under the item, then most side contact, then (z, x, y).

    Score, lexicographic and lower-better: (cells left hollow under the footprint, i.e.
    sum of z - h over it; minus the side area shared with the bin walls and the columns
    around the item, a neighbour column of height g touching min(g, z + sz) - z cells of
    the item's side; z; x; y). Same candidates, support rule and rotation tie-break as
    :class:`HeuristicPlacement`. Chosen on 20 seeded episodes (seeds 0..19), where it packed
    top faces to 72.4% against 64.1% for the default; on the 100 evaluation episodes of
    experiments/results/baselines.md the gain is smaller (TopFaceSpace-1 66.6% vs 62.8%,
    ReorientSpace-1 79.5% vs 73.7%, ReorientSpace-5 89.6% vs 90.2%).
    """

    name = "contact"
    mode = 1

    def _scan(self, bin: BinState, fx, fy, fz):
        """Plain-Python scan (the fallback when numba is absent; slow but simple)."""
        L, W, H = bin.size
        h = bin.heightmap
        n2 = len(fx)
        best = np.full(n2, NO_PROPOSAL, dtype=np.int64)
        bx, by, bz = (np.zeros(n2, dtype=np.int64) for _ in range(3))
        for r in range(n2):
            sx, sy, sz = int(fx[r]), int(fy[r]), int(fz[r])
            if sx > L or sy > W or sz > H:
                continue
            for x in range(L - sx + 1):
                for y in range(W - sy + 1):
                    win = h[x : x + sx, y : y + sy]
                    z = int(win.max())
                    if z + sz > H or not is_stable(h, (sx, sy, sz), (x, y, z)):
                        continue
                    key = contact_score(h, H, (sx, sy, sz), (x, y, z))
                    if key < best[r]:
                        best[r], bx[r], by[r], bz[r] = key, x, y, z
        return best, bx, by, bz


def side_contact(h: np.ndarray, size, position) -> int:
    """Cell faces of an item's four sides that touch a wall or a neighbouring column of the
    heightmap ``h`` (what the ``contact`` score maximizes after the hollow cells)."""
    sx, sy, sz = size
    x, y, z = position
    L, W = h.shape
    top = z + sz

    def side(cells) -> int:
        return int(np.clip(np.minimum(cells, top) - z, 0, None).sum())

    return (
        (sy * sz if x == 0 else side(h[x - 1, y : y + sy]))
        + (sy * sz if x + sx == L else side(h[x + sx, y : y + sy]))
        + (sx * sz if y == 0 else side(h[x : x + sx, y - 1]))
        + (sx * sz if y + sy == W else side(h[x : x + sx, y + sy]))
    )


def contact_score(h: np.ndarray, height: int, size, position) -> int:
    """:class:`ContactPlacement`'s score as one integer (same encoding as the kernel)."""
    sx, sy, sz = size
    x, y, z = position
    L, W = h.shape
    waste = int((z - h[x : x + sx, y : y + sy]).sum())
    contact = side_contact(h, size, position)
    smax = 2 * (L + W) * height + 1
    return (((waste * smax + (smax - 1 - contact)) * height + z) * L + x) * W + y

"""Grid bin state: height map, placed items, feasibility, EMS, cached footprint statistics.

Frame: x along L, y along W, z up; a position is the front-left-bottom cell. Items are
placed from above, so the space under the height map's surface counts as occupied: an
item at (x, y, z) does not overlap iff z >= every height under its footprint, and it is
supported (see :mod:`step_sim.packing.support`) only if z equals their maximum.

Per-state work is cached and invalidated by ``version`` (bumped by every ``place``):
footprint statistics (window maximum and count of cells at that maximum, for every
footprint up to the largest asked for) and the EMS list.
"""

from __future__ import annotations

import itertools

import numpy as np

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing.ems import compute_ems
from step_sim.packing.support import is_stable

# Height used for windows that do not fit in the bin: makes them infeasible for any item.
_BLOCKED = np.int32(1 << 20)
# Versions are unique across all bins, so a copy that diverges never hits a stale cache.
_VERSIONS = itertools.count(1)


class BinState:
    """A (L, W, H) grid bin filled bottom-up."""

    def __init__(self, size: tuple[int, int, int] = (10, 10, 10)) -> None:
        if len(size) != 3 or any(int(s) != s or s <= 0 for s in size):
            raise ConfigError(f"bin size {tuple(size)} must be three positive integers")
        self.size: tuple[int, int, int] = tuple(int(s) for s in size)  # type: ignore[assignment]
        self.heightmap = np.zeros(self.size[:2], dtype=np.int32)
        self.placed_volume = 0
        self.n_placed = 0
        self.version = next(_VERSIONS)
        self._stats: tuple[int, int, int, np.ndarray, np.ndarray] | None = None
        self._ems: tuple[int, np.ndarray] | None = None

    # ---- queries -------------------------------------------------------------------
    @property
    def volume(self) -> int:
        L, W, H = self.size
        return L * W * H

    @property
    def utilization(self) -> float:
        """Placed volume / bin volume."""
        return self.placed_volume / self.volume

    def can_place(self, size, position) -> bool:
        """In bounds, resting on the surface without overlap, and satisfying the support rule."""
        return self._why_not(size, position) is None

    def _why_not(self, size, position) -> str | None:
        sx, sy, sz = (int(s) for s in size)
        x, y, z = (int(p) for p in position)
        L, W, H = self.size
        if min(sx, sy, sz) <= 0:
            return f"size {tuple(size)} has a non-positive extent"
        if x < 0 or y < 0 or z < 0 or x + sx > L or y + sy > W or z + sz > H:
            return f"size {tuple(size)} at {tuple(position)} leaves the bin {self.size}"
        top = int(self.heightmap[x : x + sx, y : y + sy].max())
        if z < top:
            return f"size {tuple(size)} at {tuple(position)} overlaps items up to height {top}"
        if z > top:
            return f"size {tuple(size)} at {tuple(position)} floats above the surface at {top}"
        if not is_stable(self.heightmap, (sx, sy, sz), (x, y, z)):
            return f"size {tuple(size)} at {tuple(position)} fails the support rule"
        return None

    def ems(self, max_n: int = 80) -> np.ndarray:
        """(n, 6) int EMS x1,y1,z1,x2,y2,z2 (exclusive upper corner), sorted (z, y, x)."""
        if self._ems is None or self._ems[0] != self.version:
            self._ems = (self.version, compute_ems(self.heightmap, self.size[2]))
        return self._ems[1][:max_n]

    def footprint_stats(self, max_x: int, max_y: int) -> tuple[np.ndarray, np.ndarray]:
        """Window max ``M`` and count ``C`` of cells equal to it, for all footprints.

        ``M[a-1, b-1, x, y]`` is the highest cell under an (a, b) footprint at (x, y) and
        ``C`` how many cells reach it; windows leaving the bin get a huge height. Built
        separably (rows, then columns) with the (max, count) merge, which is exact because
        each step merges disjoint cell sets.
        """
        L, W, _ = self.size
        max_x, max_y = min(max_x, L), min(max_y, W)
        st = self._stats
        if st is not None and st[0] == self.version and st[1] >= max_x and st[2] >= max_y:
            return st[3], st[4]
        # cache a bit more than asked so a slightly larger item does not force a rebuild
        max_x = max(max_x, st[1] if st else 0)
        max_y = max(max_y, st[2] if st else 0)
        h = self.heightmap
        rm = np.full((max_x, L, W), _BLOCKED, dtype=np.int32)
        rc = np.zeros((max_x, L, W), dtype=np.int32)
        rm[0], rc[0] = h, 1
        for k in range(1, max_x):
            a, ac, b = rm[k - 1, : L - k], rc[k - 1, : L - k], h[k:]
            m = np.maximum(a, b)
            rm[k, : L - k] = m
            rc[k, : L - k] = ac * (a == m) + (b == m)
        M = np.full((max_x, max_y, L, W), _BLOCKED, dtype=np.int32)
        C = np.zeros((max_x, max_y, L, W), dtype=np.int32)
        M[:, 0], C[:, 0] = rm, rc
        for k in range(1, max_y):
            a, ac = M[:, k - 1, :, : W - k], C[:, k - 1, :, : W - k]
            b, bc = rm[:, :, k:], rc[:, :, k:]
            m = np.maximum(a, b)
            M[:, k, :, : W - k] = m
            C[:, k, :, : W - k] = ac * (a == m) + bc * (b == m)
        self._stats = (self.version, max_x, max_y, M, C)
        return M, C

    # ---- mutation ------------------------------------------------------------------
    def place(self, size, position, check: bool = True) -> None:
        """Place an item; raises InvalidActionError (saying why) if infeasible.

        ``check=False`` skips the feasibility test, for callers whose positions are
        feasible by construction (the env with the built-in placement module).
        """
        if check:
            why = self._why_not(size, position)
            if why is not None:
                raise InvalidActionError(f"cannot place: {why}")
        sx, sy, sz = (int(s) for s in size)
        x, y, z = (int(p) for p in position)
        self.heightmap[x : x + sx, y : y + sy] = z + sz
        self.placed_volume += sx * sy * sz
        self.n_placed += 1
        self.version = next(_VERSIONS)

    def block(self, lo, hi) -> None:
        """Mark cells ``lo <= cell < hi`` occupied by an obstacle (not a packed item).

        For something that came to rest in the bin where no item was planned (physics put a
        box elsewhere): the height map under the block's footprint rises to its top, so later
        items rest on it or avoid it; ``placed_volume`` and ``n_placed`` do not change.
        Raises InvalidActionError for an empty block or one leaving the bin.
        """
        x0, y0, z0 = (int(v) for v in lo)
        x1, y1, z1 = (int(v) for v in hi)
        L, W, H = self.size
        if not (0 <= x0 < x1 <= L and 0 <= y0 < y1 <= W and 0 <= z0 < z1 <= H):
            raise InvalidActionError(
                f"cannot block {tuple(lo)}..{tuple(hi)}: must be a non-empty box inside "
                f"the bin {self.size}"
            )
        window = self.heightmap[x0:x1, y0:y1]
        np.maximum(window, z1, out=window)
        self.version = next(_VERSIONS)

    def copy(self) -> BinState:
        new = BinState.__new__(BinState)
        new.size = self.size
        new.heightmap = self.heightmap.copy()
        new.placed_volume = self.placed_volume
        new.n_placed = self.n_placed
        new.version = self.version
        # caches are immutable once built, so sharing them is safe
        new._stats = self._stats
        new._ems = self._ems
        return new

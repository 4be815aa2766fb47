"""Naive reference implementations: brute force, no vectorization, no caching.

They define the intended behaviour in the plainest code, serve as test oracles for the
fast paths (:mod:`step_sim.packing.ems`, :class:`~step_sim.packing.placement.HeuristicPlacement`)
and as the baseline of ``step-sim bench packing``.
"""

from __future__ import annotations

import numpy as np

from step_sim.packing.bin import BinState
from step_sim.packing.ems import _levels_ems
from step_sim.packing.env import PackingEnv
from step_sim.packing.faces import FACES, N_FACES, placed_size
from step_sim.packing.placement import NO_PROPOSAL, Proposal
from step_sim.packing.support import is_stable


def naive_ems(heightmap: np.ndarray, height: int) -> np.ndarray:
    """Every box over the height map that is empty and cannot grow in any direction."""
    h = np.asarray(heightmap)
    L, W = h.shape

    def empty(x1, y1, z1, x2, y2) -> bool:
        if x1 < 0 or y1 < 0 or z1 < 0 or x2 > L or y2 > W:
            return False
        return int(h[x1:x2, y1:y2].max()) <= z1

    out = []
    for z1 in range(height):
        for x1 in range(L):
            for x2 in range(x1 + 1, L + 1):
                for y1 in range(W):
                    for y2 in range(y1 + 1, W + 1):
                        if not empty(x1, y1, z1, x2, y2):
                            continue
                        grows = (
                            empty(x1 - 1, y1, z1, x2, y2)
                            or empty(x1, y1, z1, x2 + 1, y2)
                            or empty(x1, y1 - 1, z1, x2, y2)
                            or empty(x1, y1, z1, x2, y2 + 1)
                            or empty(x1, y1, z1 - 1, x2, y2)
                        )
                        if not grows:
                            out.append((x1, y1, z1, x2, y2, height))
    out.sort(key=lambda e: (e[2], e[1], e[0], e[3], e[4]))
    return np.array(out, dtype=np.int32).reshape(-1, 6)


def naive_best(bin: BinState, size) -> tuple[tuple[int, ...], tuple[int, int, int]] | None:
    """(score, position) of the heuristic's best position for one orientation."""
    sx, sy, sz = size
    L, W, H = bin.size
    h = bin.heightmap
    best = None
    for x in range(L - sx + 1):
        for y in range(W - sy + 1):
            win = h[x : x + sx, y : y + sy]
            z = int(win.max())
            if z + sz > H or not is_stable(h, size, (x, y, z)):
                continue
            key = (z, x, y)
            if best is None or key < best[0]:
                best = (key, (x, y, z))
    return best


def naive_propose(bin: BinState, size) -> Proposal | None:
    """The heuristic placement computed by brute force over positions."""
    sx, sy, sz = size
    a = naive_best(bin, (sx, sy, sz))
    b = naive_best(bin, (sy, sx, sz)) if sx != sy else None
    if b is not None and (a is None or b[0] < a[0]):
        return Proposal(position=b[1], rotated=True, size=(sy, sx, sz))
    return None if a is None else Proposal(position=a[1], rotated=False, size=(sx, sy, sz))


class NaiveEnv(PackingEnv):
    """The env with the naive paths, for ``step-sim bench packing``'s reference.

    Every item-face and both rotations get a brute-force position scan (no dedupe of
    equal sizes, no cached footprint statistics, no compiled kernel), and the EMS are
    recomputed from scratch over all levels each step (no memo, numpy). Same results.
    """

    def _refresh(self) -> None:
        st = self._state
        n = self.n_actions
        rows = np.zeros((n, 7), np.float32)
        keys = np.full(n, NO_PROPOSAL, np.int64)
        costs = np.zeros(n)
        present = np.zeros(n, dtype=bool)
        L, W, _ = st.bin.size
        for slot, item in enumerate(st.buffer):
            for fi, face in enumerate(FACES):
                a = slot * N_FACES + fi
                present[a] = True
                size = placed_size(item.dims, face)
                p = naive_propose(st.bin, size)
                if p is None:
                    rows[a] = (*size, -1, -1, -1, 0)
                    pos = None
                else:
                    rows[a] = (*p.size, *p.position, p.rotated)
                    x, y, z = p.position
                    keys[a] = z * L * W + x * W + y
                    pos = p.position
                rotated = p.rotated if p else False
                costs[a] = self.cost_model.time_cost(item, face, rotated, pos, slot)
        mask = present & self._allowed & (keys != NO_PROPOSAL)
        keys[~mask] = NO_PROPOSAL
        self._rows, self._keys, self._mask, self._costs = rows, keys, mask, costs
        self._item_mask = present.astype(np.int8)

    def _ems_rows(self, n: int) -> np.ndarray:
        h = self._state.bin.heightmap
        height = self._state.bin.size[2]
        levels = np.unique(h)
        levels = levels[levels < height]
        if levels.size == 0:
            return np.zeros((0, 6), np.int32)
        e = _levels_ems(h, levels, height)
        return e[:n]

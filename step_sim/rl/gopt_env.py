"""Placement candidates and the placement-only training env of the learned (GOPT-like) module.

A candidate is one of an EMS's four bottom corners (the item pushed into that corner of the
EMS rectangle) x one of the two in-plane rotations, with
the item resting on the height map there (z = the highest cell under its footprint). It
is feasible iff ``BinState.can_place`` accepts it; the vectorized clauses below (inside the
bin, under the lid, floor or more than half the footprint at z) are the packing core's own
rule evaluated on its cached footprint statistics, and only the candidates that hinge on
the convex-hull clause are handed to ``BinState.can_place`` one by one.

Features per EMS token (all divided by the bin's largest side, so in [0, 1]): the EMS box
x1, y1, z1, x2, y2, z2, then per candidate slot: resting z, top after placing (z + sz),
hollow cells under the footprint / footprint area, whether the footprint fits inside the
EMS rectangle, and the share of the item's sides touching walls or neighbouring columns.

Four corners rather than GOPT's front-left-bottom one: on 20 seeded top-face episodes the
``contact`` module's choice was an EMS front-left-bottom corner in 61% of placements and
one of the four corners in 98%. GOPT's EMS tokens carry only the box; the per-candidate
features are cheap here and let a small network learn within a CPU-minutes budget
(without the side-contact share, the BC-warm-started network reached 62-64% greedy
top-face utilization against the ``contact`` teacher's 66.8% on the same 20 evaluation
episodes).

:class:`PlacementTrainEnv` is the issue's training setting: one top-face item at a time,
a :data:`DEFAULT_BIN` (10x10x10) bin unless told otherwise, dims 1..5, reward = item volume / bin volume, episode over when no
candidate is feasible.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from step_sim.packing.bin import BinState
from step_sim.packing.faces import placed_size
from step_sim.packing.items import ItemSampler

DEFAULT_BIN = (10, 10, 10)
"""Bin of the placement-only env unless its caller (the training config's ``bin_size``)
says otherwise (cells)."""
N_SLOTS = 8
"""Candidates per EMS: 4 bottom corners (front-left, back-left, front-right, back-right,
i.e. x at x1 or x2 - sx, y at y1 or y2 - sy) x 2 rotations; slot = corner * 2 + rotation."""
SLOT_FEATURES = 5
"""Features per candidate slot: resting z, top, hollow share, fits-in-EMS, side contact."""
EMS_FEATURES = 6 + SLOT_FEATURES * N_SLOTS
"""Width of one EMS token: 6 box coordinates + the features of its 8 candidate slots."""
ITEM_FEATURES = 4
"""Width of one item token: sx, sy, sz (after the rotation), rotation flag."""


@dataclass
class Candidates:
    """Candidates of one (bin, size): ``n`` EMS x 8 slots, padded to ``n_ems`` EMS."""

    ems: np.ndarray
    """(n_ems, 14) float32 EMS tokens (zeros beyond ``n``)."""
    ems_mask: np.ndarray
    """(n_ems,) bool, True for real EMS rows."""
    items: np.ndarray
    """(2, 4) float32 item tokens: unrotated, rotated."""
    feasible: np.ndarray
    """(n_ems, 8) bool: the candidate passes ``BinState.can_place``."""
    positions: np.ndarray
    """(n_ems, 8, 3) int64 (x, y, z) of each candidate (-1 where padded)."""
    sizes: np.ndarray
    """(2, 3) int64 placed size per rotation."""


def candidates(bin: BinState, size, n_ems: int = 80) -> Candidates:
    """All EMS-corner candidates of ``size`` in ``bin`` with their features and feasibility."""
    L, W, H = bin.size
    scale = float(max(L, W, H))
    sx, sy, sz = (int(s) for s in size)
    sizes = np.array([[sx, sy, sz], [sy, sx, sz]], dtype=np.int64)
    e = bin.ems(n_ems).astype(np.int64)
    n = len(e)
    ems = np.zeros((n_ems, EMS_FEATURES), np.float32)
    mask = np.zeros(n_ems, bool)
    feas = np.zeros((n_ems, N_SLOTS), bool)
    pos = np.full((n_ems, N_SLOTS, 3), -1, np.int64)
    items = np.zeros((2, ITEM_FEATURES), np.float32)
    items[:, :3] = sizes / scale
    items[1, 3] = 1.0
    if n == 0:
        return Candidates(ems, mask, items, feas, pos, sizes)
    mask[:n] = True
    ems[:n, :6] = e / scale
    h = bin.heightmap
    # prefix sums of the height map, for the hollow cells under every footprint
    ps = np.zeros((L + 1, W + 1), np.int64)
    ps[1:, 1:] = h.cumsum(0).cumsum(1)
    M, C = bin.footprint_stats(max(sx, sy), max(sx, sy))  # clipped to the bin by the core
    for k in range(N_SLOTS):
        corner, r = divmod(k, 2)
        fx, fy = int(sizes[r, 0]), int(sizes[r, 1])
        x = e[:, 3] - fx if corner in (1, 3) else e[:, 0]
        y = e[:, 4] - fy if corner in (2, 3) else e[:, 1]
        inside = (x >= 0) & (y >= 0) & (x + fx <= L) & (y + fy <= W)
        xi, yi = np.where(inside, x, 0), np.where(inside, y, 0)
        if fx <= M.shape[0] and fy <= M.shape[1]:
            z = M[fx - 1, fy - 1, xi, yi].astype(np.int64)
            c = C[fx - 1, fy - 1, xi, yi].astype(np.int64)
        else:  # footprint larger than the bin: nothing fits
            z, c = np.full(n, H + 1, np.int64), np.zeros(n, np.int64)
        ok = inside & (z + sz <= H)
        sure = ok & ((z == 0) | (2 * c > fx * fy))
        for j in np.flatnonzero(ok & ~sure):  # hull clause: the core's own check
            sure[j] = bin.can_place((fx, fy, sz), (int(x[j]), int(y[j]), int(z[j])))
        feas[:n, k] = sure
        pos[:n, k, 0], pos[:n, k, 1], pos[:n, k, 2] = x, y, z
        x2, y2 = np.minimum(xi + fx, L), np.minimum(yi + fy, W)
        hsum = ps[x2, y2] - ps[xi, y2] - ps[x2, yi] + ps[xi, yi]
        hollow = np.where(ok, z * fx * fy - hsum, 0) / float(fx * fy)
        inside_ems = (fx <= e[:, 3] - e[:, 0]) & (fy <= e[:, 4] - e[:, 1])
        base = 6 + SLOT_FEATURES * k
        ems[:n, base] = np.where(ok, z, H) / scale
        ems[:n, base + 1] = np.where(ok, z + sz, H) / scale
        ems[:n, base + 2] = hollow / scale
        ems[:n, base + 3] = inside_ems
        ems[:n, base + 4] = np.where(ok, side_contact(h, xi, yi, z, (fx, fy, sz)), 0.0)
    return Candidates(ems, mask, items, feas, pos, sizes)


def side_contact(h: np.ndarray, x, y, z, size) -> np.ndarray:
    """Share of the item's side area touching the bin walls or neighbouring columns.

    A neighbour column of height g touches ``min(g, z + sz) - z`` cells of the side (the
    side-contact term of the ``contact`` placement module), vectorized over positions.
    """
    L, W = h.shape
    fx, fy, sz = size
    top = (z + sz)[:, None]
    zz = z[:, None]
    ys = np.minimum(y[:, None] + np.arange(fy), W - 1)
    xs = np.minimum(x[:, None] + np.arange(fx), L - 1)

    def touch(g):
        return np.clip(np.minimum(g, top) - zz, 0, None).sum(axis=1)

    left = np.where(x == 0, fy * sz, touch(h[np.maximum(x - 1, 0)[:, None], ys]))
    right = np.where(x + fx >= L, fy * sz, touch(h[np.minimum(x + fx, L - 1)[:, None], ys]))
    front = np.where(y == 0, fx * sz, touch(h[xs, np.maximum(y - 1, 0)[:, None]]))
    back = np.where(y + fy >= W, fx * sz, touch(h[xs, np.minimum(y + fy, W - 1)[:, None]]))
    return (left + right + front + back) / float(2 * (fx + fy) * sz)


def stack_candidates(cs: list[Candidates]) -> Candidates:
    """Candidates of several sizes (an item's faces) in one bin, as one joint set.

    Per EMS the slots are face-major (``face * 8 + slot``); item tokens ``face * 2 + r``.
    """
    if len(cs) == 1:
        return cs[0]
    return Candidates(
        np.concatenate([cs[0].ems[:, :6], *(c.ems[:, 6:] for c in cs)], axis=1),
        cs[0].ems_mask,
        np.concatenate([c.items for c in cs]),
        np.concatenate([c.feasible for c in cs], axis=1),
        np.concatenate([c.positions for c in cs], axis=1),
        np.concatenate([c.sizes for c in cs]),
    )


class PlacementTrainEnv:
    """One item at a time; the action is a candidate index ``ems * 8 F + face * 8 + slot``.

    ``faces``: the F faces scored jointly (top only for the placement module; the three
    principal faces for GOPT_var1).
    """

    def __init__(
        self,
        bin_size=DEFAULT_BIN,
        n_ems: int = 80,
        low: int = 1,
        high: int = 5,
        faces: tuple[str, ...] = ("top",),
    ) -> None:
        self.faces = tuple(faces)
        self.bin_size = tuple(bin_size)
        self.n_ems = n_ems
        self.low, self.high = low, high
        self.bin = BinState(self.bin_size)
        self.sampler: ItemSampler | None = None
        self.cand: Candidates | None = None
        self.dims: tuple[int, int, int] | None = None

    def reset(self, rng: np.random.Generator) -> Candidates | None:
        self.bin = BinState(self.bin_size)
        self.sampler = ItemSampler(self.low, self.high, rng=rng, bin_size=self.bin_size)
        return self._next()

    def _next(self) -> Candidates | None:
        self.dims = tuple(int(d) for d in self.sampler.next().dims)
        self.cand = stack_candidates(
            [candidates(self.bin, placed_size(self.dims, f), self.n_ems) for f in self.faces]
        )
        return self.cand if self.cand.feasible.any() else None

    def step(self, action: int) -> tuple[float, Candidates | None]:
        """Place by candidate ``action``; returns (reward, next candidates or None if done)."""
        e, k = divmod(int(action), N_SLOTS * len(self.faces))
        c = self.cand
        size = tuple(int(s) for s in c.sizes[(k // N_SLOTS) * 2 + k % 2])
        self.bin.place(size, tuple(int(p) for p in c.positions[e, k]))  # checked
        reward = float(np.prod(size)) / self.bin.volume
        return reward, self._next()

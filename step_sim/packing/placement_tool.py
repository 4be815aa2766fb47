"""Tool-aware placement: a base module's choice among positions the gripper can reach.

The physics cell lowers a box into the bin with a suction-cup plate centred on the box's
top face (``step_sim.control.grasp.PLATE_HALF_M``: 210 x 130 mm, larger than the top face
of a small box). A position is *tool-feasible* if, for at least one of the two plate yaws
the executor tries (plate long axis along bin x or along bin y, see
``PickPlanner.grasp_variants``), the plate lowered onto the item's top face (height
``z + sz``) meets neither

* a neighbour column: every grid column within the plate's overhang (in cells,
  ``ceil(overhang_m / cell_m)`` on each side of the footprint, overhang_m = plate half size
  minus half the footprint, 0 where the face is larger than the plate; corner cells
  included) has a height at most ``z + sz`` (``level_ok=False``: strictly below), nor
* a bin wall: where the plate reaches past the grid edge by more than that side's gap to
  the wall (``wall_gap_m``, metres, order x-, x+, y-, y+), the item's top must reach the
  wall height (``wall_cells``, default the bin height).

:class:`ToolAwarePlacement` returns, among the stable, in-bin, tool-feasible positions, the
one the base module scores lowest (``heuristic``: (z, x, y); ``contact``:
:func:`~step_sim.packing.placement.contact_score`), over both in-plane rotations with the
base's tie-break (the unrotated one on ties). When the base module's own proposal is
tool-feasible it is returned as is (it is the lowest over a superset), so results differ
from the base only where the base would plan a position the plate cannot reach. Numpy only.
"""

from __future__ import annotations

import math

import numpy as np

from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.bin import BinState
from step_sim.packing.placement import (
    NO_PROPOSAL,
    ContactPlacement,
    HeuristicPlacement,
    Proposal,
    contact_score,
    proposals_from_rows,
)
from step_sim.packing.support import is_stable

PLATE_HALF_M = (0.105, 0.065)
"""Default plate half sizes (m): ``step_sim.control.grasp.PLATE_HALF_M`` (not imported:
packing does not depend on the control layer; a test checks they agree)."""
CELL_M = 0.08
"""Default grid cell (m): ``step_sim.sim.layout.CellLayout.cell_m``."""
BASES = {"heuristic": HeuristicPlacement, "contact": ContactPlacement}
"""The base modules a tool-aware variant restricts."""
TOOL_AWARE = {"heuristic": "heuristic-tool", "contact": "contact-tool"}
"""Base module -> the registered name of its tool-aware variant
(``step_sim.packing.placements``)."""


def footprint(position, size) -> tuple[int, int, int, int]:
    """The footprint ``(x0, y0, x1, y1)`` in cells of ``size`` at ``position`` (x, y, ...:
    a placement's front-left-bottom cell and placed size): a spot of
    ``PackingEnv.exclude_spot``."""
    x, y = int(position[0]), int(position[1])
    return x, y, x + int(size[0]), y + int(size[1])


def on_spots(spots, position, size) -> bool:
    """Whether the footprint of ``size`` at ``position`` (x, y, ...) overlaps one of
    ``spots``, footprints ``(x0, y0, x1, y1)`` in cells (``PackingEnv.exclude_spot``)."""
    x, y, x1, y1 = footprint(position, size)
    return any(x < b[2] and b[0] < x1 and y < b[3] and b[1] < y1 for b in spots)


def overhang_cells(plate_half_m: float, footprint_cells: int, cell_m: float) -> int:
    """Cells the plate reaches past one side of a footprint ``footprint_cells`` wide."""
    over = plate_half_m - footprint_cells * cell_m / 2
    return 0 if over <= 1e-9 else int(math.ceil(over / cell_m - 1e-9))


class ToolAwarePlacement:
    """``base``'s best position among tool-feasible ones (see module docstring)."""

    def __init__(
        self,
        base: str = "contact",
        plate_half_m=PLATE_HALF_M,
        cell_m: float = CELL_M,
        wall_gap_m=(0.0, 0.0, 0.0, 0.0),
        wall_cells: int | None = None,
        level_ok: bool = True,
    ) -> None:
        if base not in BASES:
            raise unknown_name("tool-aware placement base", base, BASES)
        plate = tuple(float(v) for v in plate_half_m)
        if len(plate) != 2 or min(plate) <= 0:
            raise ConfigError(f"plate_half_m {plate_half_m!r} must be two positive numbers (m)")
        if not cell_m > 0:
            raise ConfigError(f"cell_m {cell_m!r} must be positive (m)")
        gaps = tuple(float(v) for v in wall_gap_m)
        if len(gaps) != 4 or min(gaps) < 0:
            raise ConfigError(
                f"wall_gap_m {wall_gap_m!r} must be four non-negative numbers (x-, x+, y-, y+; m)"
            )
        self.base = BASES[base]()
        self.name = TOOL_AWARE[base]
        self.plate_half_m, self.cell_m, self.wall_gap_m = plate, float(cell_m), gaps
        self.wall_cells, self.level_ok = wall_cells, bool(level_ok)

    # ---- the rule ------------------------------------------------------------------
    def _yaws(self, sx: int, sy: int):
        """Per plate yaw: (half reach along x, along y in m, overhang cells x, y)."""
        a, b = self.plate_half_m
        c = self.cell_m
        for hx, hy in ((a, b), (b, a)):
            yield hx, hy, overhang_cells(hx, sx, c), overhang_cells(hy, sy, c)

    def feasible_map(self, bin: BinState, size) -> np.ndarray:
        """(L - sx + 1, W - sy + 1) bool: tool rule at each (x, y), item resting on the
        surface (z = the footprint's maximum height). Empty if the footprint does not fit."""
        L, W, H = bin.size
        sx, sy, sz = (int(v) for v in size)
        if sx > L or sy > W:
            return np.zeros((max(L - sx + 1, 0), max(W - sy + 1, 0)), bool)
        h = np.asarray(bin.heightmap, np.int64)
        z = np.lib.stride_tricks.sliding_window_view(h, (sx, sy)).max(axis=(2, 3))
        top = z + sz
        wall = H if self.wall_cells is None else int(self.wall_cells)
        c = self.cell_m
        xs = np.arange(L - sx + 1)[:, None]
        ys = np.arange(W - sy + 1)[None, :]
        g0, g1, g2, g3 = self.wall_gap_m
        ok = np.zeros(z.shape, bool)
        for hx, hy, ox, oy in self._yaws(sx, sy):
            hp = np.pad(h, ((ox, ox), (oy, oy)), constant_values=-1)
            near = np.lib.stride_tricks.sliding_window_view(hp, (sx + 2 * ox, sy + 2 * oy))
            near = near.max(axis=(2, 3))
            # the footprint's own cells are <= z < top, so including them never rejects
            cols = near <= top if self.level_ok else near < top
            cx, cy = (xs + sx / 2) * c, (ys + sy / 2) * c
            past = (
                (hx - cx > g0 + 1e-9)
                | (cx + hx - L * c > g1 + 1e-9)
                | (hy - cy > g2 + 1e-9)
                | (cy + hy - W * c > g3 + 1e-9)
            )
            ok |= cols & ~(past & (top < wall))
        return ok

    def feasible(self, bin: BinState, size, position) -> bool:
        """The tool rule for one position (x, y) of ``size`` resting on the surface."""
        m = self.feasible_map(bin, size)
        x, y = int(position[0]), int(position[1])
        return bool(m.size and 0 <= x < m.shape[0] and 0 <= y < m.shape[1] and m[x, y])

    # ---- proposals -------------------------------------------------------------------
    def _key(self, h, H, size, pos, LW, W) -> int:
        if isinstance(self.base, ContactPlacement):
            return contact_score(h, H, size, pos)
        return pos[2] * LW + pos[0] * W + pos[1]

    def _best(self, bin: BinState, size, exclude=frozenset()) -> tuple[int, tuple[int, int, int]]:
        """(key, position) of the best stable, tool-feasible position of one footprint,
        off the footprints ``exclude`` (:func:`on_spots`)."""
        L, W, H = bin.size
        sx, sy, sz = size
        if sx > L or sy > W or sz > H:
            return NO_PROPOSAL, (-1, -1, -1)
        h = bin.heightmap
        z = np.lib.stride_tricks.sliding_window_view(h, (sx, sy)).max(axis=(2, 3))
        ok = self.feasible_map(bin, size) & (z + sz <= H)
        cand = [(int(x), int(y), int(z[x, y])) for x, y in zip(*np.nonzero(ok), strict=True)]
        if exclude:
            cand = [p for p in cand if not on_spots(exclude, p, size)]
        keys = [self._key(h, H, size, p, L * W, W) for p in cand]
        for j in np.argsort(keys, kind="stable"):
            if is_stable(h, size, cand[j]):
                return int(keys[j]), cand[j]
        return NO_PROPOSAL, (-1, -1, -1)

    def propose_array(self, bin: BinState, sizes) -> tuple[np.ndarray, np.ndarray]:
        """As :meth:`HeuristicPlacement.propose_array`, tool-feasible positions only."""
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        rows, keys = self.base.propose_array(bin, s)
        rows, keys = rows.copy(), keys.copy()
        for i in range(len(s)):
            if keys[i] == NO_PROPOSAL:
                continue  # nothing fits at all
            if self.feasible(bin, rows[i, :3], rows[i, 3:5]):
                continue  # the base's best is reachable: it is the best reachable one
            rows[i], keys[i] = self._best_row(bin, s[i])
        return rows, keys

    def _best_row(self, bin: BinState, size, exclude=frozenset()) -> tuple[np.ndarray, int]:
        """(row, key) of the best stable, tool-feasible position over both in-plane
        rotations of ``size``, off the footprints ``exclude``; the unrotated one on ties."""
        size = tuple(int(v) for v in size)
        k0, p0 = self._best(bin, size, exclude)
        k1, p1 = self._best(bin, (size[1], size[0], size[2]), exclude)
        if k0 == NO_PROPOSAL and k1 == NO_PROPOSAL:
            return np.array([*size, -1, -1, -1, 0], np.int64), NO_PROPOSAL
        if k1 < k0:
            return np.array([size[1], size[0], size[2], *p1, 1], np.int64), int(k1)
        return np.array([*size, *p0, 0], np.int64), int(k0)

    def propose_excluding(self, bin: BinState, size, exclude) -> tuple[np.ndarray, int]:
        """(row, key) as one row of :meth:`propose_array` for ``size``, among the positions
        whose footprint (either rotation) overlaps none of ``exclude``, footprints
        ``(x0, y0, x1, y1)`` where the cell could not set the item down
        (``PackingEnv.exclude_spot``)."""
        spots = frozenset(tuple(int(v) for v in b) for b in exclude)
        return self._best_row(bin, size, spots)

    def propose_many(self, bin: BinState, sizes) -> list[Proposal | None]:
        return proposals_from_rows(*self.propose_array(bin, sizes))

    def propose(self, bin: BinState, size) -> Proposal | None:
        return self.propose_many(bin, [tuple(size)])[0]

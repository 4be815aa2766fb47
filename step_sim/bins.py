"""The named packing bins: the grid a task packs, in cells, and the cells kept out of it.

One definition serves the grid (``packing``: the env's ``bin_size`` and ``keep_out``), the
cell (``sim.layout.layout_for``: the grid laid on the 92 x 112 x 80 cm bin's floor, the
kept-out cells filled by fixed blocks) and the records (their ``bin`` name).

* ``paper``: the paper's 10 x 10 x 10 grid of 8 cm cells, an 80 cm cube centred on the
  bin floor (60 mm clear of the front and back walls, 160 mm of the sides): 62 % of the
  bin's volume. The grid experiments and every paper table play it.
* ``whole``: 11 x 14 x 10 cells of 8 cm, 88 x 112 x 80 cm: 95.7 % of the bin's inner floor
  and all of its height. The cell size stays 8 cm so that the item stream (dims 1..5
  cells, 8-40 cm), the mass classes, the measured cost tables and the networks' inputs
  keep their meaning; 11 x 13 (4 cm clear of each side wall) covers 88.8 % of the floor,
  under the 90 % an integrator would leave unused at most. Along the bin's width the grid
  is flush with the side walls: a box there stands 2 mm off the wall (its clearance,
  ``cartons.CLEARANCE_M``), comes down from the open side (``bridge.pose.slide_direction``)
  and is lowered by a plate the tool-aware placement keeps off the walls; along its length
  20 mm stay clear at each end. The two bottom layers of the 2 x 2 columns in each near
  corner are out of reach tool-down (the forearm's wrist housing meets the side wall,
  ``step-sim reach-map``): they are kept out, filled by fixed 16 x 16 x 16 cm corner
  blocks, so boxes may rest on them; 16 of the 1,540 cells (1.0 %).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from step_sim.errors import ConfigError, unknown_name

Cell = tuple[int, int, int]
Block = tuple[Cell, Cell]


@dataclass(frozen=True)
class GridBin:
    """A packing grid and the blocks of it that no item may take."""

    name: str
    """Registry name (what records and ``--bin`` say)."""
    size: Cell
    """(L, W, H) in cells: along world x (away from the robot), y, z."""
    keep_out: tuple[Block, ...] = ()
    """Blocks ``(lo, hi)`` of cells (``lo <= cell < hi``) filled from the start: the cell
    cannot reach them, and a fixed block stands there that boxes may rest on."""
    block_top_min_y: int = 0
    """Fewest cells along y of a footprint a physics episode sets down on a keep-out
    block's top (``EnvConfig.block_top_min_y``; measured in :mod:`step_sim.packing.block_tops`)."""

    def __post_init__(self) -> None:
        for lo, hi in self.keep_out:
            if not all(0 <= a < b <= s for a, b, s in zip(lo, hi, self.size, strict=True)):
                raise ConfigError(
                    f"bin {self.name}: keep-out block {lo}..{hi} must lie inside {self.size}"
                )

    @property
    def cells(self) -> int:
        """Cells of the grid, kept-out ones included."""
        return int(np.prod(self.size))

    @property
    def kept_out_cells(self) -> int:
        """Cells the keep-out blocks take."""
        return int(sum(np.prod(np.subtract(hi, lo)) for lo, hi in self.keep_out))


BINS: dict[str, GridBin] = {
    "paper": GridBin("paper", (10, 10, 10)),
    "whole": GridBin(
        "whole",
        (11, 14, 10),
        keep_out=(((0, 0, 0), (2, 2, 2)), ((0, 12, 0), (2, 14, 2))),
        block_top_min_y=3,
    ),
}
PAPER_BIN = "paper"
"""The grid experiments' bin, and the bin of every record written before bins had names."""
WHOLE_BIN = "whole"
"""The physical tasks' default bin."""


def grid_bin(name: str) -> GridBin:
    """The registered bin ``name`` (a one-line error listing the names otherwise)."""
    if name not in BINS:
        raise unknown_name("bin", name, BINS)
    return BINS[name]


def keep_out_json(keep_out) -> list:
    """Keep-out blocks as records write them: ``[[[x0, y0, z0], [x1, y1, z1]], ...]``."""
    return [[list(map(int, lo)), list(map(int, hi))] for lo, hi in keep_out]


def bin_name(size, keep_out=()) -> str | None:
    """The registered bin with this size and keep-out, or None (a custom grid)."""
    key = (tuple(int(s) for s in size), keep_out_json(keep_out))
    for b in BINS.values():
        if (b.size, keep_out_json(b.keep_out)) == key:
            return b.name
    return None

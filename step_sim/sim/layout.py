"""Where things stand in the cell (world frame, metres, z up).

Chosen with a reachability sweep (tests/sim/test_reach.py): with the robot base on a
0.60 m pedestal and the bin's inner near wall 0.50 m in front of the base axis, every
cell of the paper's packing grid is reachable by the suction site pointing straight down
(numpy IK within the datasheet joint ranges), and so is every conveyor pick slot.

A packing grid (``step_sim.bins``) stands centred on the bin floor
(:attr:`CellLayout.grid_origin`). The paper's 10 x 10 x 10 grid (80 cm cube) stands 60 mm
clear of the front and back walls and 160 mm of the side walls, as a palletizing
integrator centres a pattern on its pallet; the whole-bin grid (11 x 14 x 10) stands 20 mm
clear of the front and back walls and flush with the sides. A box at a wall closer than
``bridge.pose.EDGE_OPEN_M`` comes down from the open side: straight down, with the boxes'
2 mm of clearance a side, the few mm of creep in the cups and of tracking lag caught the
wall's top edge (every first-attempt suction loss of reorient-space in a 30-episode store
was at a cell against the front or left wall, before the slide). In the whole bin the
two bottom layers of the 2 x 2 columns at each near corner are out of reach tool-down
(``step-sim reach-map``); fixed filler blocks stand there (:attr:`CellLayout.keep_out`).
Moving the bin or the pedestal trades them for far-wall cells (a sweep of bin distance
0.51-0.60 m and pedestal 0.45-0.75 m left 8-57 cells unreachable), and this placement is
the one the cost tables were measured in. The
conveyor runs behind the robot (world -x) along world y so that up to five 0.46 m slots
stay within reach; the regrasp staging table stands on the robot's right (world -y).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from step_sim.bins import grid_bin
from step_sim.errors import ConfigError

MAX_SLOTS = 5


@dataclass(frozen=True)
class CellLayout:
    """Geometry of the packing cell."""

    cell_m: float = 0.08
    """Grid cell edge (m)."""
    grid: tuple[int, int, int] = (10, 10, 10)
    """The packing grid (cells along world x, y, z), centred on the bin floor; the
    join checks that it is the packing env's bin size."""
    base_height: float = 0.60
    """Pedestal height: world z of the robot base frame (m)."""
    bin_inner: tuple[float, float, float] = (0.92, 1.12, 0.80)
    """Bin inner length (world x), width (world y), depth (m); the paper's real bin."""
    bin_origin: tuple[float, float, float] = (0.50, -0.56, 0.02)
    """World position of the bin frame = inner front-left-bottom corner (m)."""
    bin_wall: float = 0.02
    """Wall and floor thickness (m)."""
    conveyor_x: float = -0.80
    """World x of the conveyor centre line (m)."""
    conveyor_height: float = 0.55
    """World z of the belt top (m)."""
    conveyor_width: float = 0.50
    """Belt width (m); boxes are at most 0.40 m."""
    slot_pitch: float = 0.46
    """Centre spacing of the pick slots along the belt (m)."""
    belt_speed: float = 0.25
    """Belt surface speed toward slot 0 (m/s); a typical parcel-conveyor speed."""
    staging_center: tuple[float, float] = (0.05, -0.95)
    """World (x, y) of the regrasp staging table centre (m)."""
    staging_size: tuple[float, float] = (0.50, 0.50)
    """Staging table top (m)."""
    keep_out: tuple = ()
    """Grid blocks ``((i0, j0, k0), (i1, j1, k1))`` out of reach tool-down
    (``step_sim.bins.GridBin.keep_out``): the bin holds a fixed filler block there."""

    def __post_init__(self) -> None:
        if self.cell_m <= 0:
            raise ConfigError(f"cell_m must be positive, got {self.cell_m}")
        fits = [int(np.floor(d / self.cell_m + 1e-9)) for d in self.bin_inner]
        if len(self.grid) != 3 or any(
            not 1 <= int(g) <= f for g, f in zip(self.grid, fits, strict=True)
        ):
            raise ConfigError(
                f"grid {self.grid} does not fit the bin: 1..{fits[0]} x 1..{fits[1]} x "
                f"1..{fits[2]} cells of {self.cell_m} m"
            )

    @property
    def grid_origin(self) -> tuple[float, float, float]:
        """World position of the packing grid's front-left-bottom corner (m): centred on
        the bin floor."""
        return tuple(
            float(o + (d - g * self.cell_m) / 2) if a < 2 else float(o)
            for a, (o, d, g) in enumerate(
                zip(self.bin_origin, self.bin_inner, self.grid, strict=True)
            )
        )

    @property
    def wall_gaps(self) -> tuple[float, float, float, float]:
        """Distance (m) from the grid's edge to the bin wall: x-, x+, y-, y+."""
        gx = (self.bin_inner[0] - self.grid[0] * self.cell_m) / 2
        gy = (self.bin_inner[1] - self.grid[1] * self.cell_m) / 2
        return (gx, gx, gy, gy)

    def slot_y(self, k: int) -> np.ndarray:
        """World y of the k slot centres, centred on y = 0; slot 0 is downstream (-y end)."""
        if not 1 <= k <= MAX_SLOTS:
            raise ConfigError(f"buffer size k must be 1..{MAX_SLOTS}, got {k}")
        return (np.arange(k) - (k - 1) / 2) * self.slot_pitch


DEFAULT_LAYOUT = CellLayout()
"""The cell with the paper's 10 x 10 x 10 grid (``step_sim.bins.BINS['paper']``): the
layout the cost tables were calibrated in."""


def layout_for(bin_name: str) -> CellLayout:
    """The cell laid out for the registered bin ``bin_name`` (``step_sim.bins.BINS``): the
    same robot, belt and bin as :data:`DEFAULT_LAYOUT`, with that bin's grid and keep-out."""
    b = grid_bin(bin_name)
    return dataclasses.replace(DEFAULT_LAYOUT, grid=b.size, keep_out=b.keep_out)

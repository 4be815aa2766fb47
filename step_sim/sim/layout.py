"""Where things stand in the cell (world frame, metres, z up).

Chosen with a reachability sweep (tests/sim/test_reach.py): with the robot base on a
0.60 m pedestal and the bin's inner near wall 0.50 m in front of the base axis, every
cell of the 11 x 14 x 10 grid is reachable by the suction site pointing straight down
(numpy IK within the datasheet joint ranges), and so is every conveyor pick slot. The
conveyor runs behind the robot (world -x) along world y so that up to five 0.46 m slots
stay within reach; the regrasp staging table stands on the robot's right (world -y).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from step_sim.errors import ConfigError

MAX_SLOTS = 5


@dataclass(frozen=True)
class CellLayout:
    """Geometry of the packing cell."""

    cell_m: float = 0.08
    """Grid cell edge (m): the bin holds an 11 x 14 x 10 grid of them."""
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

    def __post_init__(self) -> None:
        if self.cell_m <= 0:
            raise ConfigError(f"cell_m must be positive, got {self.cell_m}")

    @property
    def bin_grid(self) -> tuple[int, int, int]:
        """Whole cells that fit in the bin."""
        return tuple(int(np.floor(d / self.cell_m + 1e-9)) for d in self.bin_inner)

    def slot_y(self, k: int) -> np.ndarray:
        """World y of the k slot centres, centred on y = 0; slot 0 is downstream (-y end)."""
        if not 1 <= k <= MAX_SLOTS:
            raise ConfigError(f"buffer size k must be 1..{MAX_SLOTS}, got {k}")
        return (np.arange(k) - (k - 1) / 2) * self.slot_pitch


DEFAULT_LAYOUT = CellLayout()

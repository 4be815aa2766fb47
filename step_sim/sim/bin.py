"""The 92 x 112 x 80 cm bin: floor and four walls as static collision geometry.

Bin frame = world axes translated to the inner front-left-bottom corner
(`CellLayout.bin_origin`). The packing grid stands centred on the bin floor: grid cell
(i, j, k) spans [i, i+1) * cell_m along x, etc. from `CellLayout.grid_origin` (docs/design.md). The wall on the robot's side (bin x = 0) is the "front".
Where the grid keeps cells out of reach (`CellLayout.keep_out`), a fixed filler block of
exactly those cells stands on the floor, so the boxes the grid rests on it are supported.
"""

from __future__ import annotations

import numpy as np
from dm_control import composer, mjcf

from step_sim.errors import ConfigError
from step_sim.sim.layout import CellLayout


class Bin(composer.Entity):
    """Open-top bin; entity attached at the world origin, geometry placed from the layout."""

    def _build(self, layout: CellLayout) -> None:
        self.layout = layout
        self.origin = np.array(layout.bin_origin, float)
        self.grid_origin = np.array(layout.grid_origin, float)
        self.inner = np.array(layout.bin_inner, float)
        self.cell_m = layout.cell_m
        self._mjcf_root = mjcf.RootElement(model="bin")
        wb = self._mjcf_root.worldbody
        (L, W, H), t, o = self.inner, layout.bin_wall, self.origin
        colour = (0.25, 0.45, 0.7, 1)
        parts = {
            "floor": ((o[0] + L / 2, o[1] + W / 2, o[2] - t / 2), (L / 2 + t, W / 2 + t, t / 2)),
            "wall_front": ((o[0] - t / 2, o[1] + W / 2, o[2] + H / 2), (t / 2, W / 2 + t, H / 2)),
            "wall_back": (
                (o[0] + L + t / 2, o[1] + W / 2, o[2] + H / 2),
                (t / 2, W / 2 + t, H / 2),
            ),
            "wall_left": ((o[0] + L / 2, o[1] - t / 2, o[2] + H / 2), (L / 2, t / 2, H / 2)),
            "wall_right": ((o[0] + L / 2, o[1] + W + t / 2, o[2] + H / 2), (L / 2, t / 2, H / 2)),
        }
        self.geoms = {
            name: wb.add(
                "geom",
                name=name,
                type="box",
                pos=pos,
                size=size,
                rgba=colour if name != "floor" else (0.55, 0.6, 0.65, 1),
                friction=(0.5, 0.005, 0.0001),
            )
            for name, (pos, size) in parts.items()
        }
        for n, (lo, hi) in enumerate(layout.keep_out):
            lo_w = self.grid_origin + np.asarray(lo, float) * self.cell_m
            hi_w = self.grid_origin + np.asarray(hi, float) * self.cell_m
            name = f"filler{n}"
            self.geoms[name] = wb.add(
                "geom",
                name=name,
                type="box",
                pos=(lo_w + hi_w) / 2,
                size=(hi_w - lo_w) / 2,
                rgba=(0.45, 0.4, 0.35, 1),
                friction=(0.5, 0.005, 0.0001),
            )
        top = o + [L / 2, W / 2, 2.6]
        self.camera = wb.add("camera", name="bin_top", pos=top, xyaxes=(1, 0, 0, 0, 1, 0), fovy=45)

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def grid(self) -> tuple[int, int, int]:
        return self.layout.grid

    def cell_to_world(self, i: float, j: float, k: float) -> np.ndarray:
        """World position of the front-left-bottom corner of grid cell (i, j, k)."""
        return self.grid_origin + np.array([i, j, k], float) * self.cell_m

    def placement_center(self, position, size) -> np.ndarray:
        """World centre of a box of grid size `size` whose FLB cell is `position`."""
        position, size = np.asarray(position, float), np.asarray(size, float)
        gi = np.asarray(self.grid)
        if np.any(position < 0) or np.any(position + size > gi):
            raise ConfigError(
                f"placement {tuple(position)} + {tuple(size)} outside grid {tuple(gi)}"
            )
        return self.cell_to_world(*(position + size / 2))

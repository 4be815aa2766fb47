"""The cell arena: floor, lights, overview camera, robot pedestal, staging table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from dm_control import composer

from step_sim.sim.layout import CellLayout

ARENA_XML = Path(__file__).resolve().parents[2] / "assets" / "cell" / "arena.xml"


class CellArena(composer.Arena):
    """Global options (2 ms, implicitfast, island sleep) and the static furniture."""

    def _build(self, layout: CellLayout, name: str = "packing_cell") -> None:
        super()._build(name=name, xml_path=str(ARENA_XML))
        self.layout = layout
        wb = self.mjcf_model.worldbody
        h = layout.base_height
        wb.add(
            "geom",
            name="pedestal",
            type="box",
            size=(0.3, 0.3, h / 2),
            pos=(0, 0, h / 2),
            rgba=(0.3, 0.32, 0.35, 1),
        )
        sx, sy = layout.staging_size
        cx, cy = layout.staging_center
        top = layout.conveyor_height
        self.staging_top_center = np.array([cx, cy, top])
        wb.add(
            "geom",
            name="staging_table",
            type="box",
            size=(sx / 2, sy / 2, top / 2),
            pos=(cx, cy, top / 2),
            rgba=(0.55, 0.5, 0.42, 1),
            friction=(0.6, 0.005, 0.0001),
        )
        self.robot_mount = wb.add("site", name="robot_mount", pos=(0, 0, h), group=5)

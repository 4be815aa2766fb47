"""Conveyor buffer: a static belt with a surface velocity and k pick slots with stops.

The belt is one static box geom whose ``surfacevel`` moves its surface toward world -y
(MuJoCo 4: the contact sees a moving surface, no joints). Each slot ends downstream in a
30 mm high stop bar; a box fed into a slot is carried by belt friction against that stop
and rests there (then island sleep freezes it). Slot 0 is the most downstream one.

Advancing the queue: a real indexing conveyor would drop the stops in turn; here the
task teleports each box behind the picked slot just upstream of the next slot's stop
and lets the belt carry it the last few centimetres (`PackingTask.advance`). The belt
runs after every feed, so boxes are always pressed against their stop.
"""

from __future__ import annotations

import numpy as np
from dm_control import composer, mjcf

from step_sim.sim.layout import CellLayout

STOP_HEIGHT = 0.03
"""Stop bar height above the belt (m)."""
STOP_THICKNESS = 0.02
"""Stop bar thickness along the belt (m)."""
FEED_GAP = 0.02
"""A fed box starts this far upstream of its stop (m) and is carried onto it."""
BELT_FRICTION = 0.8
"""Rubber belt on corrugated board, mu ~0.6-0.9 (conveyor-belt handbooks); 0.8 used."""


class Conveyor(composer.Entity):
    """Static belt + stop bars; positions in world coordinates (entity attached at the origin)."""

    def _build(self, layout: CellLayout, k: int) -> None:
        self.layout, self.k = layout, k
        self._mjcf_root = mjcf.RootElement(model="conveyor")
        wb = self._mjcf_root.worldbody
        ys = layout.slot_y(k)
        self.slot_centers_y = ys
        y0 = ys[0] - layout.slot_pitch / 2 - STOP_THICKNESS
        y1 = ys[-1] + layout.slot_pitch / 2 + 0.40  # infeed section upstream of the last slot
        x, top, width = layout.conveyor_x, layout.conveyor_height, layout.conveyor_width
        self.belt = wb.add(
            "geom",
            name="belt",
            type="box",
            size=(width / 2, (y1 - y0) / 2, 0.02),
            pos=(x, (y0 + y1) / 2, top - 0.02),
            rgba=(0.12, 0.12, 0.13, 1),
            friction=(BELT_FRICTION, 0.005, 0.0001),
            surfacevel=(0, -layout.belt_speed, 0, 0, 0, 0),
        )
        frame_h = top - 0.04
        wb.add(
            "geom",
            name="frame",
            type="box",
            size=(width / 2 + 0.03, (y1 - y0) / 2, frame_h / 2),
            pos=(x, (y0 + y1) / 2, frame_h / 2),
            rgba=(0.35, 0.38, 0.42, 1),
        )
        self.stop_y = ys - layout.slot_pitch / 2  # downstream edge of each slot
        self.stops = []
        for i, sy in enumerate(self.stop_y):
            self.stops.append(
                wb.add(
                    "geom",
                    name=f"stop{i}",
                    type="box",
                    size=(width / 2, STOP_THICKNESS / 2, STOP_HEIGHT / 2),
                    pos=(x, sy - STOP_THICKNESS / 2, top + STOP_HEIGHT / 2),
                    rgba=(0.9, 0.75, 0.1, 1),
                )
            )

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    def rest_position(self, slot: int, size_world: np.ndarray) -> np.ndarray:
        """Centre of a box resting against the stop of `slot` (size given in world axes)."""
        self._check(slot)
        sx, sy, sz = size_world
        return np.array(
            [
                self.layout.conveyor_x,
                self.stop_y[slot] + sy / 2 + 0.0005,
                self.layout.conveyor_height + sz / 2,
            ]
        )

    def feed_position(self, slot: int, size_world: np.ndarray) -> np.ndarray:
        """Where a fed box is put: FEED_GAP upstream of its rest position."""
        return self.rest_position(slot, size_world) + [0.0, FEED_GAP, 0.0]

    def slot_pose(self, slot: int) -> tuple[np.ndarray, float]:
        """(world point on the belt at the slot centre, yaw of boxes in the slot)."""
        self._check(slot)
        return np.array(
            [self.layout.conveyor_x, self.slot_centers_y[slot], self.layout.conveyor_height]
        ), BOX_YAW

    def _check(self, slot: int) -> None:
        if not 0 <= slot < self.k:
            from step_sim.errors import ConfigError

            raise ConfigError(f"conveyor slot {slot} out of range 0..{self.k - 1}")


BOX_YAW = np.pi / 2
"""Boxes on the belt are yawed +90 deg: item x (l) along world +y (the belt), item -y (front
face) toward world +x, i.e. toward the robot base that stands on the +x side of the belt."""
BOX_QUAT = np.array([np.cos(BOX_YAW / 2), 0.0, 0.0, np.sin(BOX_YAW / 2)])
"""Quaternion (w, x, y, z) of a box on the conveyor."""


def size_in_world(size_item: np.ndarray) -> np.ndarray:
    """Item-frame extents (l, w, h) -> world-axis extents on the conveyor (yaw +90 deg)."""
    length, width, height = size_item
    return np.array([width, length, height])

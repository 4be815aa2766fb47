"""Time-cost models: how long packing an item through a face takes.

``assigned`` (the paper's, Sec. "Time Costs"): reorientation penalty top 0, front 1,
left 2, right 2, back 3, plus a surface penalty 0 / 2 / 4 for the grasped face's category
(smooth / taped / labeled). Its ``scale`` is 7, the largest possible cost.

``table`` reads a calibrated JSON with schema ``step-sim.costs/1`` (docs/design.md)::

    {"schema": "step-sim.costs/1", "units": "s", "scale": 30.0,
     "source": {...},
     "faces": {"top": {"0": {"mean": 3.1, "std": .., "fail_rate": .., "n": ..},
                       "1": {...}, "2": {...}},
               "front": {...}, "back": {...}, "left": {...}, "right": {...}},
     "size_class": {"edges": [8, 27], "add": [0.0, 0.4, 0.9]},      # optional
     "distance": {"origin": [x, y], "per_cell": 0.05},                # optional
     "low_box_faces": {"max_h_cells": 1,                              # optional
                       "faces": {"left": {"0": {"mean": 25.6, ...}, ...}, ...}}}

The cost of (item, face) is ``faces[face][str(surface category)]["mean"]``, plus, if
present, ``size_class.add[i]`` where i counts the ``edges`` (item volumes in cells) that
the item's volume reaches, plus ``distance.per_cell`` times the Euclidean distance in
cells from ``origin`` to the placed footprint's centre. ``low_box_faces`` (calibrated
separately, ``step-sim calibrate``) replaces the face mean, for the faces and categories it
lists, when the item is at most ``max_h_cells`` high (``dims[2]``, its height as it stands
on the conveyor): a side face of such a box is one cell high, and the 210 x 130 mm gripper
plate grasping it from the side meets the belt or the staging table below it (shipped
calibration, assets/costs/measured_trials.json: 0 of 66 side-face trials of such boxes
placed, against 19 of 27 for side faces one cell *wide* but taller, so width is not the
criterion); its mean is the burned time plus the fallback, as for any unfinished
calibration trial. Unknown keys are ignored.
``scale`` is the file's ``scale`` if given, else its largest mean.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Protocol

from step_sim.errors import ConfigError, RecordError, unknown_name
from step_sim.packing.faces import FACES
from step_sim.packing.items import Item

COSTS_SCHEMA = "step-sim.costs/1"

# Paper, Sec. "Time Costs": reorientation penalties and surface-category penalties.
ASSIGNED_REORIENT = {"top": 0.0, "front": 1.0, "back": 3.0, "left": 2.0, "right": 2.0}
ASSIGNED_SURFACE = (0.0, 2.0, 4.0)


class CostModel(Protocol):
    name: str
    scale: float

    def time_cost(self, item: Item, face: str, rotated: bool, position) -> float: ...

    def describe(self) -> dict: ...


class AssignedCost:
    """The paper's assigned costs (units, scale 7)."""

    name = "assigned"
    scale = 7.0
    position_dependent = False

    def time_cost(self, item: Item, face: str, rotated: bool = False, position=None) -> float:
        if face not in ASSIGNED_REORIENT:
            raise unknown_name("face", face, FACES)
        return ASSIGNED_REORIENT[face] + ASSIGNED_SURFACE[item.surfaces[face]]

    def describe(self) -> dict:
        return {
            "name": self.name,
            "scale": self.scale,
            "reorient": dict(ASSIGNED_REORIENT),
            "surface": list(ASSIGNED_SURFACE),
        }


class TableCost:
    """Costs in seconds from a ``step-sim.costs/1`` table (see module docstring)."""

    name = "table"

    def __init__(self, data: dict, path: str | None = None) -> None:
        if not isinstance(data, dict) or data.get("schema") != COSTS_SCHEMA:
            got = data.get("schema") if isinstance(data, dict) else type(data).__name__
            raise RecordError(f"cost table schema must be {COSTS_SCHEMA!r}, got {got!r}")
        faces = data.get("faces")
        if not isinstance(faces, dict) or set(faces) != set(FACES):
            raise RecordError(f"cost table 'faces' must have exactly the keys {FACES}")
        self.means: dict[str, tuple[float, float, float]] = {}
        for face in FACES:
            try:
                row = tuple(float(faces[face][str(c)]["mean"]) for c in range(3))
            except (KeyError, TypeError, ValueError) as exc:
                raise RecordError(
                    f"cost table face {face!r} needs categories '0','1','2' with a numeric 'mean'"
                ) from exc
            if any(not math.isfinite(m) or m < 0 for m in row):
                raise RecordError(
                    f"cost table face {face!r} has a negative or non-finite mean {row}"
                )
            self.means[face] = row
        self.size_class = data.get("size_class")
        if self.size_class is not None:
            edges, add = self.size_class.get("edges"), self.size_class.get("add")
            if (
                not isinstance(edges, list)
                or not isinstance(add, list)
                or len(add) != len(edges) + 1
            ):
                raise RecordError(
                    "cost table 'size_class' needs 'edges' (n) and 'add' (n + 1) lists"
                )
        self.low = _low_box_faces(data.get("low_box_faces"))
        self.distance = data.get("distance")
        self.position_dependent = self.distance is not None
        if self.distance is not None and (
            len(self.distance.get("origin", ())) != 2 or "per_cell" not in self.distance
        ):
            raise RecordError("cost table 'distance' needs 'origin' [x, y] and 'per_cell'")
        largest = max(max(r) for r in self.means.values())
        self.scale = float(data.get("scale", largest))
        if not self.scale > 0:
            raise RecordError(f"cost table scale {self.scale} must be positive")
        self.path = path
        self.data = data

    @classmethod
    def from_json(cls, path: str | Path) -> TableCost:
        p = Path(path)
        try:
            data = json.loads(p.read_text())
        except FileNotFoundError:
            raise ConfigError(f"cost table {str(p)!r} does not exist") from None
        except json.JSONDecodeError as exc:
            raise RecordError(f"cost table {str(p)!r} is not valid JSON: {exc}") from None
        return cls(data, path=str(p))

    def time_cost(self, item: Item, face: str, rotated: bool = False, position=None) -> float:
        if face not in self.means:
            raise unknown_name("face", face, FACES)
        cost = self.means[face][item.surfaces[face]]
        if self.low is not None and item.dims[2] <= self.low[0] and face in self.low[1]:
            cost = self.low[1][face].get(item.surfaces[face], cost)
        if self.size_class is not None:
            cost += float(
                self.size_class["add"][sum(item.volume >= e for e in self.size_class["edges"])]
            )
        if self.distance is not None and position is not None:
            from step_sim.packing.faces import placed_size

            sx, sy, _ = placed_size(item.dims, face, rotated)
            ox, oy = self.distance["origin"]
            d = math.hypot(position[0] + sx / 2 - ox, position[1] + sy / 2 - oy)
            cost += float(self.distance["per_cell"]) * d
        return cost

    def describe(self) -> dict:
        out = {"name": self.name, "scale": self.scale, "units": self.data.get("units", "s")}
        if self.path:
            out["path"] = self.path
        out["source"] = self.data.get("source", {})
        out["faces"] = {f: list(self.means[f]) for f in FACES}
        return out


def _low_box_faces(block) -> tuple[int, dict[str, dict[int, float]]] | None:
    """``low_box_faces`` as (max_h_cells, face -> category -> mean); None if absent."""
    if block is None:
        return None
    try:
        max_cells = int(block["max_h_cells"])
        faces = {
            str(face): {int(c): float(e["mean"]) for c, e in cats.items()}
            for face, cats in block["faces"].items()
        }
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise RecordError(
            "cost table 'low_box_faces' needs 'max_h_cells' (int) and 'faces': "
            "{face: {category: {'mean': seconds}}}"
        ) from exc
    for face, cats in faces.items():
        if face not in FACES:
            raise unknown_name("low_box_faces face", face, FACES)
        if any(c not in (0, 1, 2) or not math.isfinite(m) or m < 0 for c, m in cats.items()):
            raise RecordError(
                f"cost table low_box_faces[{face!r}] needs categories 0..2 with non-negative means"
            )
    if max_cells < 1:
        raise RecordError(f"cost table low_box_faces max_h_cells {max_cells} must be >= 1")
    return max_cells, faces


def make_cost_model(name_or_path: str) -> CostModel:
    """``"assigned"``, ``"table:<path>"`` or a path ending in ``.json``."""
    if not isinstance(name_or_path, str):
        if callable(getattr(name_or_path, "time_cost", None)) and hasattr(name_or_path, "scale"):
            return name_or_path  # already a cost model object
        raise ConfigError(f"cost model {name_or_path!r} is neither a name nor a cost model")
    if name_or_path == "assigned":
        return AssignedCost()
    if name_or_path.startswith("table:"):
        return TableCost.from_json(name_or_path[len("table:") :])
    if name_or_path.endswith(".json"):
        return TableCost.from_json(name_or_path)
    raise unknown_name("cost model", name_or_path, ["assigned", "table:<path>", "<path>.json"])

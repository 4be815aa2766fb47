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
                       "faces": {"left": {"0": {"mean": 25.6, ...}, ...}, ...}},
     "mass_classes": {"names": [...], "edges_kg": [...], "cell_m": 0.08}}  # optional,
                                          # with per-cell "mass": {class: {"mean": ..}}

The cost of (item, face) is ``faces[face][str(surface category)]["mean"]``, plus, if
present, ``size_class.add[i]`` where i counts the ``edges`` (item volumes in cells) that
the item's volume reaches, plus ``distance.per_cell`` times the Euclidean distance in
cells from ``origin`` to the placed footprint's centre. ``low_box_faces`` (calibrated
separately, ``step-sim calibrate``) replaces the face mean, for the faces and categories it
lists, when the item is at most ``max_h_cells`` high (``dims[2]``, its height as it stands
on the conveyor): a side face of such a box is one cell high, and the 210 x 130 mm gripper
plate grasping it from the side meets the belt or the staging table below it (the
calibration of commit 112c379, its measured_trials.json: 0 of 66 side-face trials of such boxes
placed, against 19 of 27 for side faces one cell *wide* but taller, so width is not the
criterion); its mean is the burned time plus the fallback, as for any unfinished
calibration trial. With ``mass_classes`` (``costs_mass.py``) the face mean is first
replaced by the mean of the item's mass class where the cell lists that class (an item's
mass comes from its dims and the cell's carton density, ``step_sim.cartons``); a low box's
``low_box_faces`` mean still takes precedence, since its failures are the plate's geometry.
A table without these blocks loads as before. Unknown keys are ignored.
With ``slot`` (``costs_slot.py``) an item in buffer position ``s`` gets the block's
per-face addend for belt slot ``s``, and with ``height`` (``costs_height.py``) an action
placed at height z gets ``offset + per_cell * z`` last.
``scale`` is the file's ``scale`` if given, else its largest mean.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

from step_sim.checks import MAX_SECONDS, number
from step_sim.errors import ConfigError, RecordError, unknown_name
from step_sim.files import read_json
from step_sim.packing.costs_height import height_term
from step_sim.packing.costs_mass import mass_term
from step_sim.packing.costs_slot import slot_term
from step_sim.packing.faces import FACES
from step_sim.packing.items import Item

COSTS_SCHEMA = "step-sim.costs/1"

# Paper, Sec. "Time Costs": reorientation penalties and surface-category penalties.
ASSIGNED_REORIENT = {"top": 0.0, "front": 1.0, "back": 3.0, "left": 2.0, "right": 2.0}
ASSIGNED_SURFACE = (0.0, 2.0, 4.0)


class CostModel(Protocol):
    name: str
    scale: float

    def time_cost(
        self, item: Item, face: str, rotated: bool, position, slot: int | None = None
    ) -> float: ...

    def describe(self) -> dict: ...


class AssignedCost:
    """The paper's assigned costs (units, scale 7)."""

    name = "assigned"
    scale = 7.0
    position_dependent = False

    def time_cost(
        self, item: Item, face: str, rotated: bool = False, position=None, slot=None
    ) -> float:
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
        self.means: dict[str, tuple[float, float, float]] = {
            face: tuple(_cell(faces[face], f"faces.{face}", c) for c in range(3)) for face in FACES
        }
        self.size_class = _size_class(data.get("size_class"))
        self.low = _low_box_faces(data.get("low_box_faces"))
        self.mass = mass_term(data)
        self.distance = _distance(data.get("distance"))
        self.slot = slot_term(data)
        self.height = height_term(data)
        self.position_dependent = self.distance is not None or self.height is not None
        largest = max(max(r) for r in self.means.values())
        self.scale = _number(data.get("scale", largest), "scale", positive=True)
        self.path = path
        self.data = data

    @classmethod
    def from_json(cls, path: str | Path) -> TableCost:
        p = Path(path)
        if not p.exists():
            raise ConfigError(f"cost table {str(p)!r} does not exist")
        return cls(read_json(p, "cost table"), path=str(p))

    def time_cost(
        self, item: Item, face: str, rotated: bool = False, position=None, slot=None
    ) -> float:
        """Seconds for ``item`` through ``face`` (``slot``: its buffer position, for the
        table's slot term; ``position``: its placed cell, for the distance and height
        terms)."""
        if face not in self.means:
            raise unknown_name("face", face, FACES)
        cost = self.means[face][item.surfaces[face]]
        if self.mass is not None:
            by_class = self.mass.mean(item.dims, face, item.surfaces[face])
            cost = cost if by_class is None else by_class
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
        if self.slot is not None:
            cost = max(0.0, cost + self.slot.offset(face, slot))
        if self.height is not None and position is not None:
            cost = max(0.0, cost + self.height.add(position[2]))
        return cost

    def describe(self) -> dict:
        out = {"name": self.name, "scale": self.scale, "units": self.data.get("units", "s")}
        if self.path:
            out["path"] = self.path
        out["source"] = self.data.get("source", {})
        out["faces"] = {f: list(self.means[f]) for f in FACES}
        if self.slot is not None:
            out["slot"] = {
                "task": self.slot.task,
                "add": {f: list(self.slot.add[f]) for f in FACES},
            }
        if self.height is not None:
            out["height"] = {"offset": self.height.offset, "per_cell": self.height.per_cell}
        if self.mass is not None:
            out["mass_classes"] = {
                "names": list(self.mass.names),
                "edges_kg": list(self.mass.edges_kg),
            }
        return out


def _number(value, field: str, positive: bool = False, hi: float | None = MAX_SECONDS) -> float:
    """A finite number >= 0 (> 0 with ``positive``), at most ``hi`` (seconds:
    :data:`~step_sim.checks.MAX_SECONDS`), for table field ``field``."""
    return number(value, f"cost table {field}", lo=0.0, lo_open=positive, hi=hi, error=RecordError)


CELL_FIELDS = {"std": MAX_SECONDS, "retries": None, "speed_level": None, "n": None}
"""Optional numeric fields of a table cell (all >= 0, seconds at most the bound given);
``fail_rate`` is checked to [0, 1]."""


def _cell(cats, where: str, category: int) -> float:
    """The checked mean of one (face, surface category) cell of a table."""
    cell = cats.get(str(category)) if isinstance(cats, dict) else None
    if not isinstance(cell, dict) or "mean" not in cell:
        raise RecordError(f"cost table {where} needs categories '0','1','2', each with a 'mean'")
    where = f"{where}.{category}"
    for key, hi in CELL_FIELDS.items():
        if key in cell and cell[key] is not None:
            _number(cell[key], f"{where}.{key}", hi=hi)
    if cell.get("fail_rate") is not None and _number(cell["fail_rate"], f"{where}.fail_rate") > 1:
        raise RecordError(f"cost table {where}.fail_rate {cell['fail_rate']} must be in [0, 1]")
    return _number(cell["mean"], f"{where}.mean")


def _size_class(block) -> dict | None:
    """``size_class``: increasing volume ``edges`` (n, cells) and ``add`` (n + 1, >= 0 s)."""
    if block is None:
        return None
    edges, add = (block.get("edges"), block.get("add")) if isinstance(block, dict) else (0, 0)
    if not isinstance(edges, list) or not isinstance(add, list) or len(add) != len(edges) + 1:
        raise RecordError("cost table 'size_class' needs 'edges' (n) and 'add' (n + 1) lists")
    edges = [_number(e, f"size_class.edges[{i}]", hi=None) for i, e in enumerate(edges)]
    add = [_number(a, f"size_class.add[{i}]") for i, a in enumerate(add)]
    if any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
        raise RecordError(f"cost table size_class.edges {edges} must increase strictly")
    return {"edges": edges, "add": add}


def _distance(block) -> dict | None:
    """``distance``: ``origin`` [x, y] (cells) and ``per_cell`` (>= 0 s per cell)."""
    if block is None:
        return None
    if not isinstance(block, dict) or "per_cell" not in block:
        raise RecordError("cost table 'distance' needs 'origin' [x, y] and 'per_cell'")
    origin = block.get("origin")
    if not isinstance(origin, list) or len(origin) != 2:
        raise RecordError(f"cost table distance.origin {origin!r} must be [x, y]")
    for i, c in enumerate(origin):
        if isinstance(c, bool) or not isinstance(c, int | float) or not math.isfinite(c):
            raise RecordError(f"cost table distance.origin[{i}] {c!r} must be a finite number")
    return {
        "origin": [float(c) for c in origin],
        "per_cell": _number(block["per_cell"], "distance.per_cell"),
    }


def _low_box_faces(block) -> tuple[int, dict[str, dict[int, float]]] | None:
    """``low_box_faces`` as (max_h_cells, face -> category -> mean); None if absent."""
    if block is None:
        return None
    try:
        max_cells = int(block["max_h_cells"])
        faces = {
            str(face): {
                int(c): _number(e["mean"], f"low_box_faces.{face}.{c}.mean")
                for c, e in cats.items()
            }
            for face, cats in block["faces"].items()
        }
    except RecordError:
        raise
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


COST_MODEL_FORMS = ("assigned", "table:<path>", "<path>.json")
"""How a command line or a config names a cost model (:meth:`CostModelSpec.parse`)."""


@dataclass(frozen=True)
class CostModelSpec:
    """Which cost model prices the actions: the assigned units, or a measured table."""

    table: str | None = None
    """Path of a ``step-sim.costs/1`` table; None: the assigned costs."""

    @classmethod
    def parse(cls, value) -> CostModelSpec:
        """A spec, or its text: ``assigned``, a table's path (``table:<path>`` too)."""
        if isinstance(value, CostModelSpec):
            return value
        if not isinstance(value, str | Path):
            raise ConfigError(f"cost model {value!r} is neither a name nor a table path")
        text = str(value)
        if text == "assigned":
            return cls()
        path = text.removeprefix("table:")
        if not path:
            raise unknown_name("cost model", text, COST_MODEL_FORMS)
        return cls(path)

    @property
    def assigned(self) -> bool:
        return self.table is None

    def text(self) -> str:
        """``assigned`` or the table's path (what :meth:`parse` reads back)."""
        return "assigned" if self.table is None else self.table

    def build(self) -> CostModel:
        return AssignedCost() if self.table is None else TableCost.from_json(self.table)


ASSIGNED_COSTS = CostModelSpec()
"""The assigned cost model (the paper's units), the default everywhere."""


def make_cost_model(spec) -> CostModel:
    """The cost model of a :class:`CostModelSpec`, of its text (``assigned``,
    ``table:<path>`` or a path ending in ``.json``), or a cost model object as it is."""
    if not isinstance(spec, CostModelSpec | str):
        if callable(getattr(spec, "time_cost", None)) and hasattr(spec, "scale"):
            return spec  # already a cost model object
        raise ConfigError(f"cost model {spec!r} is neither a name nor a cost model")
    if isinstance(spec, str) and not (
        spec == "assigned" or spec.startswith("table:") or spec.endswith(".json")
    ):
        raise unknown_name("cost model", spec, COST_MODEL_FORMS)
    return CostModelSpec.parse(spec).build()

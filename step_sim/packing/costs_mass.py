"""The cost table's optional mass axis (``step-sim.costs/1``, read by ``TableCost``).

A table written by ``step-sim calibrate`` names its mass classes once::

    "mass_classes": {"names": ["light", "medium", "heavy"], "edges_kg": [1.14, 3.0],
                     "cell_m": 0.08, ...}

and gives, per face and surface category, the figures of each class's trials::

    "faces": {"top": {"0": {"mean": 6.1, ..., "mass": {"light": {"mean": 5.2, ...},
                                                        "heavy": {"mean": 7.9, ...}}}}}

An item's class is that of its mass, which the packing core derives from its grid dims
with the one carton density the physics cell builds its boxes with
(``step_sim.cartons.carton_mass`` at the table's ``cell_m``): packing items carry dims
and surfaces, no mass. A class a cell does not list keeps the cell's own mean, and a table
without ``mass_classes`` (written before the mass axis) has no mass term at all.
"""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.cartons import CELL_M, carton_mass, mass_class
from step_sim.checks import MAX_SECONDS, number
from step_sim.errors import RecordError

CATEGORIES = ("0", "1", "2")
"""The surface categories of a table's face rows (``TableCost`` checks they are there)."""


@dataclass(frozen=True)
class MassTerm:
    """Per (face, category) means by mass class, and how an item's class is found."""

    names: tuple[str, ...]
    """Class names, lightest first."""
    edges_kg: tuple[float, ...]
    """Class edges (kg), increasing; ``names[i]`` for a mass reaching ``i`` edges."""
    cell_m: float
    """Grid cell edge (m) the item dims are converted with."""
    means: dict[str, dict[int, dict[str, float]]]
    """face -> category -> class -> mean seconds (only the classes a cell lists)."""

    def item_class(self, dims) -> str:
        """The mass class of an item of grid size ``dims``."""
        return mass_class(carton_mass(dims, self.cell_m), self.edges_kg, self.names)

    def mean(self, dims, face: str, category: int) -> float | None:
        """The class mean for this item and face, None if the cell has none."""
        return self.means.get(face, {}).get(category, {}).get(self.item_class(dims))


def _fail(msg: str) -> RecordError:
    return RecordError(f"cost table {msg}")


def _number(value, field: str, positive: bool = False) -> float:
    return number(
        value, f"cost table {field}", lo=0.0, lo_open=positive, hi=MAX_SECONDS, error=RecordError
    )


def _classes(block) -> tuple[tuple[str, ...], tuple[float, ...], float]:
    """``mass_classes`` as (names, edges_kg, cell_m), checked."""
    if not isinstance(block, dict):
        raise _fail("'mass_classes' needs 'names' (n + 1) and 'edges_kg' (n)")
    names, edges = block.get("names"), block.get("edges_kg")
    if not isinstance(names, list) or not isinstance(edges, list):
        raise _fail("'mass_classes' needs 'names' (n + 1) and 'edges_kg' (n) lists")
    if len(names) != len(edges) + 1 or len(set(names)) != len(names):
        raise _fail(f"mass_classes: {len(names)} distinct names needed for {len(edges)} edges")
    edges = [_number(e, f"mass_classes.edges_kg[{i}]", True) for i, e in enumerate(edges)]
    if any(b <= a for a, b in zip(edges, edges[1:], strict=False)):
        raise _fail(f"mass_classes.edges_kg {edges} must increase strictly")
    cell_m = _number(block.get("cell_m", CELL_M), "mass_classes.cell_m", True)
    return tuple(str(n) for n in names), tuple(edges), cell_m


def mass_term(data: dict) -> MassTerm | None:
    """The table's mass axis (means checked finite and >= 0), or None for a table
    without ``mass_classes``."""
    block = data.get("mass_classes")
    if block is None:
        if any("mass" in cats[c] for cats in data["faces"].values() for c in CATEGORIES):
            raise _fail("cells have 'mass' blocks but the table has no 'mass_classes'")
        return None
    names, edges, cell_m = _classes(block)
    means: dict[str, dict[int, dict[str, float]]] = {}
    for face, cats in data["faces"].items():
        for cat in CATEGORIES:
            per = cats[cat].get("mass")
            if per is None:
                continue
            if not isinstance(per, dict) or any(not isinstance(e, dict) for e in per.values()):
                raise _fail(f"faces.{face}.{cat}.mass must map class names to cells")
            unknown = sorted(set(per) - set(names))
            if unknown:
                raise _fail(f"faces.{face}.{cat}.mass: unknown classes {unknown}; known {names}")
            means.setdefault(face, {})[int(cat)] = {
                c: _number(e.get("mean"), f"faces.{face}.{cat}.mass.{c}.mean")
                for c, e in per.items()
            }
    return MassTerm(names, edges, cell_m, means)

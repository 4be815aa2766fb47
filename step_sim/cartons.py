"""The cartons' physical constants, shared by the grid core and the physics cell.

One definition of the graspable faces, the carton density, the edge clearance and the mass of a box of grid
size (l, w, h): ``step_sim.sim.boxes`` builds its MuJoCo boxes with it, the packing
``TableCost`` prices an item by its mass class with it, and the calibration draws its
boxes by class with it. It lives at the top level because neither layer may import the
other (tests/test_layers.py): ``packing`` never imports ``sim`` and ``sim`` never imports
``packing``.

Mass classes (:data:`MASS_CLASSES`, :data:`MASS_EDGES_KG`) are the tertiles of the mass of
the default item stream (``packing.items.ItemSampler``: l, w, h independent and uniform in
1..5 cells, so each of the 125 dims triples has probability 1/125) at ``cell_m`` 0.08.
The mass takes only 125 values with ties (permutations), so no edge splits the stream in
exact thirds. The classes follow the usual tertile rule on :func:`stream_masses`: light is
at or below the 1/3 quantile (1.134 kg, itself a stream mass), heavy above the 2/3
quantile (2.916 kg), each edge rounded to a value strictly between that quantile and the
next heavier stream mass (1.149 and 3.116 kg): light < 1.14 kg (44 of 125 triples,
35.2 %), medium 1.14-3.0 kg (43, 34.4 %), heavy >= 3.0 kg (38, 30.4 %). That is one of
the two splits whose shares are closest to 1/3 in the sum of squares (the other swaps the
light and heavy shares). tests/test_cartons.py re-derives them from the distribution.
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Sequence

import numpy as np

from step_sim.errors import ConfigError

FACES: tuple[str, ...] = ("top", "front", "back", "left", "right")
"""A carton's five graspable faces by outward normal in the conveyor frame (top +z, front -y,
back +y, left -x, right +x; the bottom is never grasped), in the packing core's action order
(``packing.faces``: action = slot * 5 + index). One list for the grid, the cell, the cost
table and the calibration."""
CELL_M = 0.08
"""Default grid cell edge (m), docs/design.md "Frames, faces, units"."""
CARTON_DENSITY = 200.0
"""Box mass density (kg/m^3). The parcel carriers' dimensional-weight divisor of 139 in^3/lb
(UPS/FedEx domestic rates) equals 199 kg/m^3: the density above which a parcel is billed by
actual weight, i.e. a typical upper bound for cartons with contents. 40 cm cube -> 12.4 kg,
below the IRB 2600's 20 kg payload."""
CLEARANCE_M = 0.004
"""Box edge = dims * cell_m - CLEARANCE_M, so neighbouring boxes on the grid leave 4 mm gaps."""
SURFACES = ("smooth", "taped", "labeled")
"""Surface categories by index (an item's ``surfaces[face]``): plain cardboard, tape or
plastic film, a paper label (the seal model's order, ``sim.gripper.SealModel``)."""
MASS_CLASSES = ("light", "medium", "heavy")
"""Mass class names, lightest first (the tertiles of the default stream, module docstring)."""
MASS_EDGES_KG = (1.14, 3.0)
"""Class edges (kg): light < 1.14 <= medium < 3.0 <= heavy (derivation: module docstring)."""


def carton_size_m(dims: Sequence[int], cell_m: float = CELL_M) -> np.ndarray:
    """Edge lengths (l, w, h) in metres of a box of grid size ``dims``, clearance included."""
    return np.asarray(dims, float) * cell_m - CLEARANCE_M


def carton_mass(dims: Sequence[int], cell_m: float = CELL_M) -> float:
    """Mass (kg) of a box of grid size ``dims``: its volume times :data:`CARTON_DENSITY`."""
    return float(np.prod(carton_size_m(dims, cell_m)) * CARTON_DENSITY)


def mass_class(
    mass_kg: float, edges: Sequence[float] = MASS_EDGES_KG, names: Sequence[str] = MASS_CLASSES
) -> str:
    """The class of ``mass_kg``: ``names[i]`` where i counts the ``edges`` it reaches."""
    if len(names) != len(edges) + 1:
        raise ConfigError(f"{len(names)} mass class names for {len(edges)} edges; need one more")
    return names[sum(mass_kg >= e for e in edges)]


def stream_masses(low: int = 1, high: int = 5, cell_m: float = CELL_M) -> np.ndarray:
    """The masses of every dims triple of the uniform ``low..high`` stream, each equally
    likely, sorted (the distribution the mass classes are the tertiles of)."""
    dims = itertools.product(range(low, high + 1), repeat=3)
    return np.sort([carton_mass(d, cell_m) for d in dims])


def class_shares(masses: np.ndarray, edges: Sequence[float] = MASS_EDGES_KG) -> list[float]:
    """Share of ``masses`` (equally likely) in each class of ``edges``."""
    idx = np.searchsorted(np.asarray(edges, float), np.asarray(masses, float), side="right")
    return [float(np.mean(idx == i)) for i in range(len(edges) + 1)]


@functools.cache
def class_triples(
    name: str, low: int = 1, high: int = 5, cell_m: float = CELL_M
) -> tuple[tuple[int, int, int], ...]:
    """The dims triples of the uniform ``low..high`` stream whose mass is in class ``name``."""
    if name not in MASS_CLASSES:
        raise ConfigError(f"mass class {name!r}; allowed: {', '.join(MASS_CLASSES)}")
    return tuple(
        d
        for d in itertools.product(range(low, high + 1), repeat=3)
        if mass_class(carton_mass(d, cell_m)) == name
    )


def draw_dims_in_class(
    rng: np.random.Generator, name: str, low: int = 1, high: int = 5, cell_m: float = CELL_M
) -> tuple[int, int, int]:
    """Dims from the uniform ``low..high`` stream restricted to mass class ``name``: one of
    the class's triples, uniformly (each keeps its stream probability, as rejection would)."""
    triples = class_triples(name, low, high, cell_m)
    if not triples:
        raise ConfigError(f"no box of {low}..{high} cells is {name} ({MASS_EDGES_KG} kg edges)")
    return triples[int(rng.integers(len(triples)))]

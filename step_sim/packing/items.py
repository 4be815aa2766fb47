"""Items (integer cuboids with a surface category per face) and seeded item streams.

Surface categories (paper, Sec. "Reward"/time costs): 0 smooth, 1 taped/plastic-covered,
2 packaging-labeled; each face's category is drawn uniformly.

Samplers:
* ``variable_share=None``: every dim uniform in ``low..high`` (paper default 1..5 for a
  10x10x10 bin: min(L,W,H)/10 <= d <= min(L,W,H)/2).
* ``variable_share=p``: the variability study (paper Sec. "Effect of Variability"): dims in
  ``low..high`` (default 1..6); with probability p a "variable" item (max dim - min dim
  >= 3), otherwise a "uniform" one (all dims within 2 of each other). Drawn by rejection
  from the uniform cube, so each class is uniform over its own dims.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from step_sim.errors import ConfigError, InfeasibleItemError
from step_sim.packing.faces import FACES, placed_size

SURFACE_CATEGORIES = (0, 1, 2)


@dataclass(frozen=True)
class Item:
    """One cuboid item as seen on the conveyor."""

    id: int
    """Position in the stream (0, 1, 2, ...)."""
    dims: tuple[int, int, int]
    """(l, w, h) in grid cells, in the conveyor frame."""
    surfaces: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FACES, 0))
    """face -> surface category (0 smooth, 1 taped, 2 labeled)."""

    @property
    def volume(self) -> int:
        a, b, c = self.dims
        return a * b * c

    def to_json(self) -> dict:
        return {"id": self.id, "dims": list(self.dims), "surfaces": dict(self.surfaces)}


def check_item_fits(dims: tuple[int, ...], bin_size: tuple[int, int, int], faces=FACES) -> None:
    """Raise InfeasibleItemError unless ``dims`` fit an empty bin in some allowed face."""
    if len(dims) != 3 or any(int(d) != d or d <= 0 for d in dims):
        raise InfeasibleItemError(
            f"item dims {tuple(dims)} must be three positive integers (bin size {tuple(bin_size)})"
        )
    for face in faces:
        for rot in (False, True):
            s = placed_size(tuple(int(d) for d in dims), face, rot)
            if all(a <= b for a, b in zip(s, bin_size, strict=True)):
                return
    raise InfeasibleItemError(
        f"item dims {tuple(dims)} fit bin size {tuple(bin_size)} in none of the faces {tuple(faces)}"
    )


def make_item(id: int, dims, surfaces: dict[str, int] | None = None, bin_size=None) -> Item:
    """Build a validated Item (optionally checking it fits an empty ``bin_size``)."""
    dims = tuple(int(d) for d in dims)
    if bin_size is not None:
        check_item_fits(dims, tuple(bin_size))
    elif len(dims) != 3 or min(dims) <= 0:
        raise InfeasibleItemError(f"item dims {dims} must be three positive integers")
    surfaces = dict.fromkeys(FACES, 0) if surfaces is None else dict(surfaces)
    if set(surfaces) != set(FACES) or any(v not in SURFACE_CATEGORIES for v in surfaces.values()):
        raise ConfigError(
            f"item surfaces {surfaces} must map each of {FACES} to one of {SURFACE_CATEGORIES}"
        )
    return Item(id=int(id), dims=dims, surfaces=surfaces)


class ItemSampler:
    """Seeded, reproducible item stream; ``next()`` yields ids 0, 1, 2, ... in order."""

    def __init__(
        self,
        low: int = 1,
        high: int | None = None,
        variable_share: float | None = None,
        rng: np.random.Generator | None = None,
        bin_size: tuple[int, int, int] | None = None,
    ) -> None:
        if high is None:
            high = 5 if variable_share is None else 6
        if not (isinstance(low, int | np.integer) and isinstance(high, int | np.integer)):
            raise ConfigError(f"item dims range must be integers, got low={low!r} high={high!r}")
        if low <= 0 or high < low:
            raise InfeasibleItemError(
                f"item dims range {low}..{high} must satisfy 1 <= low <= high"
            )
        if variable_share is not None:
            if not 0.0 <= float(variable_share) <= 1.0:
                raise ConfigError(f"variable_share {variable_share!r} must lie in [0, 1]")
            if high - low < 3:
                raise ConfigError(
                    f"variable items need max-min >= 3, impossible in dims range {low}..{high}"
                )
        if bin_size is not None and low > min(bin_size):
            raise InfeasibleItemError(
                f"item dims range {low}..{high}: even a {low}x{low}x{low} item exceeds "
                f"bin size {tuple(bin_size)}"
            )
        self.low, self.high = int(low), int(high)
        self.variable_share = None if variable_share is None else float(variable_share)
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self._next_id = 0

    def _dims(self) -> tuple[int, int, int]:
        draw = lambda: self.rng.integers(self.low, self.high + 1, size=3)  # noqa: E731
        if self.variable_share is None:
            d = draw()
        else:
            variable = self.rng.random() < self.variable_share
            while True:  # rejection: each class keeps the uniform distribution over its dims
                d = draw()
                spread = int(d.max() - d.min())
                if (spread >= 3) if variable else (spread <= 2):
                    break
        return (int(d[0]), int(d[1]), int(d[2]))

    def next(self) -> Item:
        dims = self._dims()
        cats = self.rng.integers(0, len(SURFACE_CATEGORIES), size=len(FACES))
        item = Item(self._next_id, dims, {f: int(c) for f, c in zip(FACES, cats, strict=True)})
        self._next_id += 1
        return item

    __next__ = next

    def __iter__(self):
        return self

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

import copy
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

    BLOCK = 64
    """Items drawn per generator call; the stream depends on it, so it is fixed."""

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
        self._block: tuple[list, list] | None = None
        self._pos = 0

    def _draw_block(self) -> None:
        """Draw the next ``BLOCK`` items' dims and surfaces at once (numpy calls are costly)."""
        n = self.BLOCK
        lo, hi = self.low, self.high + 1
        if self.variable_share is None:
            dims = self.rng.integers(lo, hi, size=(n, 3))
        else:
            variable = self.rng.random(n) < self.variable_share
            dims = np.empty((n, 3), dtype=np.int64)
            for want, rows in (
                (True, np.flatnonzero(variable)),
                (False, np.flatnonzero(~variable)),
            ):
                got = np.empty((0, 3), dtype=np.int64)
                while len(got) < len(rows):  # rejection keeps each class uniform over its dims
                    d = self.rng.integers(lo, hi, size=(2 * len(rows) + 8, 3))
                    spread = d.max(axis=1) - d.min(axis=1)
                    got = np.concatenate([got, d[(spread >= 3) if want else (spread <= 2)]])
                dims[rows] = got[: len(rows)]
        cats = self.rng.integers(0, len(SURFACE_CATEGORIES), size=(n, len(FACES)))
        self._block = (dims.tolist(), cats.tolist())
        self._pos = 0

    def next(self) -> Item:
        if self._block is None or self._pos == self.BLOCK:
            self._draw_block()
        dims, cats = self._block
        d, c = dims[self._pos], cats[self._pos]
        self._pos += 1
        item = Item(self._next_id, (d[0], d[1], d[2]), dict(zip(FACES, c, strict=True)))
        self._next_id += 1
        return item

    def copy(self, rng: np.random.Generator | None = None) -> ItemSampler:
        """Independent copy at the same point of the stream (or continuing with ``rng``).

        With ``rng`` the copy forgets the items already drawn into its block, so nothing
        of the real stream's future leaks into it (used by search).
        """
        new = ItemSampler.__new__(ItemSampler)
        new.__dict__.update(self.__dict__)
        if rng is None:
            new.rng = copy.deepcopy(self.rng)
        else:
            new.rng, new._block, new._pos = rng, None, 0
        return new

    __next__ = next

    def __iter__(self):
        return self


def episode_sampler(
    seed: int,
    low: int = 1,
    high: int | None = None,
    variable_share: float | None = None,
    bin_size: tuple[int, int, int] | None = None,
) -> ItemSampler:
    """The item stream of the episode with env seed ``seed`` (what ``PackingEnv.reset``
    draws; the CEM placement tuner replays the same streams without an env)."""
    (child,) = np.random.SeedSequence(int(seed)).spawn(1)
    return ItemSampler(low, high, variable_share, rng=np.random.default_rng(child),
                       bin_size=bin_size)  # fmt: skip

"""A preference w = (w_space, w_time): the one definition and its one check.

A preference is a point of the 2-simplex: two finite, non-negative weights summing to 1
(within :data:`SUM_TOL`). Anything else is refused with a one-line error, never
normalised silently: ``0.3,0.4`` may be a typo for ``0.3,0.7`` as well as a ratio, and
the network was trained only on the simplex. Pure numpy (the packing core's commands
parse preferences without importing torch).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from step_sim.errors import ConfigError

SUM_TOL = 1e-6
"""How far from 1 the two weights may sum (float round-off of decimal input)."""


def check_preference(w, what: str = "preference") -> np.ndarray:
    """``w`` as a float64 array [w_space, w_time]; ConfigError unless it is on the simplex."""
    try:
        values = [float(v) for v in np.asarray(w, dtype=float).ravel()]
    except (TypeError, ValueError):
        raise ConfigError(f"{what} {w!r} must be two numbers [w_space, w_time]") from None
    if len(values) != 2:
        raise ConfigError(
            f"{what} {values} must have 2 weights [w_space, w_time], got {len(values)}"
        )
    if not all(math.isfinite(v) for v in values):
        raise ConfigError(f"{what} {values} must be finite (no NaN or infinity)")
    if min(values) < 0:
        raise ConfigError(f"{what} {values}: weights must be >= 0")
    if abs(sum(values) - 1.0) > SUM_TOL:
        raise ConfigError(
            f"{what} {values} must sum to 1 (sums to {sum(values):g}), e.g. 0.95,0.05"
        )
    return np.asarray(values, np.float64)


def parse_preference(text: str) -> np.ndarray:
    """``'a,b'`` -> array([a, b]) on the simplex (see :func:`check_preference`)."""
    try:
        parts = [float(p) for p in str(text).split(",")]
    except ValueError:
        raise ConfigError(
            f"preference {text!r} must be two numbers 'a,b', e.g. 0.95,0.05"
        ) from None
    return check_preference(parts, f"preference {text!r}")


@dataclass(frozen=True)
class Preference:
    """A checked preference: ``space`` + ``time`` = 1, both finite and >= 0.

    Iterates as ``(space, time)`` and converts with ``np.asarray`` to the float64 array
    the policies and the env take."""

    space: float
    """w_space: the weight of the utilization objective."""
    time: float
    """w_time: the weight of the time objective."""

    def __post_init__(self) -> None:
        w = check_preference((self.space, self.time))
        object.__setattr__(self, "space", float(w[0]))
        object.__setattr__(self, "time", float(w[1]))

    @classmethod
    def of(cls, w, what: str = "preference") -> Preference:
        """``w`` as a Preference: a Preference, two numbers, or ``'a,b'`` text."""
        if isinstance(w, Preference):
            return w
        values = parse_preference(w) if isinstance(w, str) else check_preference(w, what)
        return cls(float(values[0]), float(values[1]))

    def array(self) -> np.ndarray:
        """[w_space, w_time] as a float64 array."""
        return np.array([self.space, self.time], np.float64)

    def __iter__(self):
        yield self.space
        yield self.time

    def __len__(self) -> int:
        return 2

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        return self.array() if dtype is None else self.array().astype(dtype)

    def text(self) -> str:
        """``'a,b'`` as ``--preference`` reads it."""
        return f"{self.space:g},{self.time:g}"


DEFAULT_PREFERENCE = Preference(0.5, 0.5)
"""The preference of a command or spec that names none: the two objectives weighed alike."""

"""Range checks shared by every typed config and file schema of step-sim.

Each returns the checked value (as ``int`` or ``float``) or raises ``error`` (default
:class:`~step_sim.errors.ConfigError`) with one line that names the field, the bad value
and the allowed range. Booleans are not numbers here, strings never convert, and NaN or
infinity never pass.
"""

from __future__ import annotations

import math

from step_sim.errors import ConfigError

MAX_SECONDS = 3600.0
"""The most seconds one action's figure in a cost table may hold (a mean, an addend, a
term): an hour, where measured means are 3-30 s. Larger values are refused when the table
loads (a mean of 1e308 would overflow the first sum to infinity, and fail only when a
record is written)."""


def _describe(lo, hi, lo_open: bool, hi_open: bool) -> str:
    parts = []
    if lo is not None:
        parts.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        parts.append(f"{'<' if hi_open else '<='} {hi:g}")
    return " and ".join(parts) or "finite"


def number(
    value,
    field: str,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    error: type[Exception] = ConfigError,
) -> float:
    """A finite real number in the given range (``lo_open``: strictly above ``lo``)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
        raise error(
            f"{field} {value!r} must be a finite number ({_describe(lo, hi, lo_open, hi_open)})"
        )
    low_bad = lo is not None and (value <= lo if lo_open else value < lo)
    high_bad = hi is not None and (value >= hi if hi_open else value > hi)
    if low_bad or high_bad:
        raise error(f"{field} {value!r} must be {_describe(lo, hi, lo_open, hi_open)}")
    return float(value)


def integer(
    value,
    field: str,
    lo: int | None = None,
    hi: int | None = None,
    error: type[Exception] = ConfigError,
) -> int:
    """An integer (not a bool) in ``[lo, hi]``."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise error(f"{field} {value!r} must be an integer ({_describe(lo, hi, False, False)})")
    return int(number(value, field, lo, hi, error=error))

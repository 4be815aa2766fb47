"""95 % intervals for the physics rows: Wilson for rates, percentile bootstrap for means.

One module so that `evaluate --sim`, the bench and the calibration report quote the same
statistics. Pure numpy; both helpers are deterministic (the bootstrap draws from a seeded
generator), so a row printed twice from the same records is the same row.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from step_sim.errors import ConfigError

Z95 = 1.959963984540054
"""The standard normal's 97.5 % quantile (two-sided 95 %)."""
BOOTSTRAP_DRAWS = 2000
"""Resamples of a bootstrap interval (percentile method)."""


@dataclass(frozen=True)
class Interval:
    """A point estimate with its 95 % interval [lo, hi]; ``n`` observations behind it."""

    value: float
    """The estimate (a rate in [0, 1] or a mean)."""
    lo: float
    """Lower 95 % bound."""
    hi: float
    """Upper 95 % bound."""
    n: int
    """Observations (trials for a rate, samples for a mean)."""

    def scaled(self, factor: float) -> Interval:
        """The same interval times ``factor`` (e.g. 100 for a percentage)."""
        return Interval(self.value * factor, self.lo * factor, self.hi * factor, self.n)

    def to_json(self, digits: int = 4) -> dict:
        return {
            "value": round(float(self.value), digits),
            "lo": round(float(self.lo), digits),
            "hi": round(float(self.hi), digits),
            "n": int(self.n),
        }

    def text(self, fmt: str = ".1f") -> str:
        """``value [lo, hi]`` with ``fmt``; ``-`` when there were no observations."""
        if self.n == 0:
            return "-"
        return f"{self.value:{fmt}} [{self.lo:{fmt}}, {self.hi:{fmt}}]"


def wilson(successes: int, trials: int, z: float = Z95) -> Interval:
    """Wilson score interval of a binomial rate; (0, 0, 1) for zero trials."""
    if trials < 0 or successes < 0 or successes > trials:
        raise ConfigError(f"wilson needs 0 <= successes <= trials, got {successes} of {trials}")
    if trials == 0:
        return Interval(0.0, 0.0, 1.0, 0)
    p = successes / trials
    denom = 1.0 + z * z / trials
    centre = (p + z * z / (2 * trials)) / denom
    half = z * np.sqrt(p * (1 - p) / trials + z * z / (4 * trials * trials)) / denom
    return Interval(p, max(0.0, centre - half), min(1.0, centre + half), trials)


def resample(
    n: int, seed: int | np.random.Generator = 0, draws: int = BOOTSTRAP_DRAWS
) -> np.ndarray:
    """``(draws, n)`` indices into ``n`` observations, each row one bootstrap resample drawn
    with replacement (a seed or a generator the caller goes on drawing from)."""
    if draws < 1:
        raise ConfigError(f"bootstrap draws must be >= 1, got {draws}")
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return rng.integers(0, n, size=(draws, n))


def percentile_bounds(samples, level: float = 0.95) -> tuple:
    """The percentile method's [lo, hi] of bootstrap ``samples`` along their first axis
    (floats for one statistic per resample, arrays for a vector statistic)."""
    if not 0 < level < 1:
        raise ConfigError(f"interval level must be in (0, 1), got {level}")
    a = (1 - level) / 2
    lo, hi = np.quantile(np.asarray(samples, float), [a, 1 - a], axis=0)
    if np.ndim(lo) == 0:
        return float(lo), float(hi)
    return lo, hi


def bootstrap(
    stat, n: int, seed: int = 0, draws: int = BOOTSTRAP_DRAWS, level: float = 0.95
) -> tuple[float, float]:
    """Percentile interval of ``stat(idx)`` over ``draws`` resamples ``idx`` of ``n``
    observations (for a statistic that is not a plain mean: a ratio, a hypervolume, a fit)."""
    return percentile_bounds([stat(idx) for idx in resample(n, seed, draws)], level)


def bootstrap_mean(
    values: Sequence[float], seed: int = 0, draws: int = BOOTSTRAP_DRAWS, level: float = 0.95
) -> Interval:
    """Percentile bootstrap interval of the mean (``draws`` resamples, seeded)."""
    x = np.asarray(values, float)
    if draws < 1:
        raise ConfigError(f"bootstrap draws must be >= 1, got {draws}")
    if not 0 < level < 1:
        raise ConfigError(f"interval level must be in (0, 1), got {level}")
    if x.size == 0:
        return Interval(0.0, 0.0, 0.0, 0)
    if x.size == 1:
        return Interval(float(x[0]), float(x[0]), float(x[0]), 1)
    lo, hi = percentile_bounds(x[resample(x.size, seed, draws)].mean(axis=1), level)
    return Interval(float(x.mean()), lo, hi, int(x.size))

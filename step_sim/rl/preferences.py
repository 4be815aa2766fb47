"""Preference vectors w = (w_space, w_time) on the 2-simplex (paper: 50, uniform)."""

from __future__ import annotations

import numpy as np

from step_sim.errors import ConfigError
from step_sim.packing.preference import parse_preference

__all__ = ["PreferenceSampler", "parse_preference", "preference_set"]


def preference_set(n: int = 50) -> np.ndarray:
    """``n`` preferences evenly spaced on the simplex, w_space from 0 to 1, shape (n, 2).

    The paper draws 50 vectors uniformly from the simplex; evenly spaced points are the
    deterministic version of that (same coverage, no seed needed).
    """
    if n < 2:
        raise ConfigError(f"need at least 2 preferences, got {n}")
    w = np.linspace(0.0, 1.0, n)
    return np.stack([w, 1.0 - w], axis=1).astype(np.float32)


class PreferenceSampler:
    """Draws one preference per episode from the fixed set (or always returns ``fixed``).

    ``focus`` > 0 (our deviation from the paper's uniform draw): with that probability
    w_space is drawn uniformly from [focus_low, 1] instead. Per-step space rewards are
    ~10x smaller than time rewards (a 27-cell item gives 0.027, a cost-2 face 0.29), so
    every w_space below ~0.9 yields nearly the same min-time behaviour and the space-time
    trade-off lives in [0.9, 1]; a uniform draw spends ~90 % of the episodes outside it.
    """

    def __init__(self, rng: np.random.Generator, n: int = 50, fixed=None, focus: float = 0.0,
                 focus_low: float = 0.85):  # fmt: skip
        self.rng = rng
        self.prefs = preference_set(n)
        self.fixed = None if fixed is None else np.asarray(fixed, np.float32)
        self.focus, self.focus_low = float(focus), float(focus_low)

    def sample(self) -> np.ndarray:
        if self.fixed is not None:
            return self.fixed.copy()
        if self.focus > 0 and self.rng.random() < self.focus:
            w = self.rng.uniform(self.focus_low, 1.0)
            return np.array([w, 1.0 - w], np.float32)
        return self.prefs[self.rng.integers(len(self.prefs))].copy()

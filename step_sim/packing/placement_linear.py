"""The linear placement module: every stable position scored by weighted afterstate features.

:class:`LinearPlacement` (registered as ``cem``) looks at the bin as it would be after each
candidate placement, describes it by the :data:`~step_sim.packing._linear_kernel.FEATURES`
(hollow cells, side contact, heights, bumpiness, plateaus, room left for large items...)
and takes the lowest ``weights . features``. The candidates and the support rule are the
heuristic module's. The weights are learned, not hand-set: the cross-entropy method of
:mod:`step_sim.packing.placement_cem` tunes them on the utilization of seeded episodes
(the approach of Szita & Lorincz 2006, "Learning Tetris using the noisy cross-entropy
method", Neural Computation 18(12)). They live in a ``step-sim.placement-weights/1`` JSON
file; the shipped one is ``assets/checkpoints/placement_cem.json``.

A proposal's key is the score times 1e6, rounded, so a face-choosing baseline that
compares keys across faces (``reorient-space``) compares afterstate scores.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from step_sim.errors import RecordError
from step_sim.files import read_json, write_json
from step_sim.packing._linear_kernel import FEATURES, KEY_SCALE, N_FEATURES, linear_scan
from step_sim.packing.bin import BinState
from step_sim.packing.placement import NO_PROPOSAL, HeuristicPlacement

WEIGHTS_SCHEMA = "step-sim.placement-weights/1"
_CHECKPOINTS = Path(__file__).resolve().parents[2] / "assets" / "checkpoints"
SHIPPED_WEIGHTS = {
    "cem": _CHECKPOINTS / "placement_cem.json",
    "cem-fits": _CHECKPOINTS / "placement_cem_fits.json",
}
"""The shipped weights by placement name (``make demo``'s repository layout), both tuned on
top-face-space episodes: ``cem`` before the ``fits`` feature existed (its weight 0; the
module the ``cem`` results and ``step_cem_k5.pt`` were made on), ``cem-fits`` with it
(better under both face rules on held-out streams: ``experiments/results/cem_holdout_*``)."""
DEFAULT_WEIGHTS = SHIPPED_WEIGHTS["cem"]


@dataclass(frozen=True)
class PlacementWeights:
    """One weight per feature, with where the weights came from."""

    weights: tuple[float, ...]
    """Weight of each of :data:`FEATURES`, in that order (lower score wins)."""
    provenance: dict = field(default_factory=dict, compare=False)
    """How they were obtained (tuner config, generations, seeds, validation utilization)."""

    def __post_init__(self) -> None:
        if len(self.weights) != N_FEATURES:
            raise RecordError(
                f"placement weights: {len(self.weights)} values for {N_FEATURES} features {FEATURES}"
            )
        bad = [f for f, w in zip(FEATURES, self.weights, strict=True) if not math.isfinite(w)]
        if bad:
            raise RecordError(f"placement weights: non-finite weight for {', '.join(bad)}")

    def array(self) -> np.ndarray:
        return np.asarray(self.weights, dtype=np.float64)

    def to_json(self) -> dict:
        return {
            "schema": WEIGHTS_SCHEMA,
            "weights": dict(zip(FEATURES, map(float, self.weights), strict=True)),
            "provenance": self.provenance,
        }

    def save(self, path: str | Path) -> Path:
        """Write atomically (a torn weights file is never left behind)."""
        return write_json(path, self.to_json())


LATER_FEATURES: tuple[str, ...] = ("fits",)
"""Features added after the first weights files were written (those tuned 16). A file
without them loads them at weight 0, which leaves its score, and every placement it picks,
unchanged; the provenance says so."""


ADDED_AT_ZERO = "added at weight 0 after tuning (the score, and so every placement, is unchanged)"


def load_weights(path: str | Path) -> PlacementWeights:
    """Weights from a ``step-sim.placement-weights/1`` file; a wrong schema, a missing (other
    than :data:`LATER_FEATURES`) or unknown feature or a non-number is a one-line
    RecordError naming it."""
    data = read_json(path, "placement weights")
    if not isinstance(data, dict) or data.get("schema") != WEIGHTS_SCHEMA:
        got = data.get("schema") if isinstance(data, dict) else type(data).__name__
        raise RecordError(
            f"placement weights {str(path)!r}: schema must be {WEIGHTS_SCHEMA!r}, got {got!r}"
        )
    table = data.get("weights")
    added = [f for f in LATER_FEATURES if isinstance(table, dict) and f not in table]
    if added:
        table = {**table, **dict.fromkeys(added, 0.0)}
    if not isinstance(table, dict) or set(table) != set(FEATURES):
        have = sorted(table) if isinstance(table, dict) else type(table).__name__
        raise RecordError(
            f"placement weights {str(path)!r}: 'weights' must name exactly the features "
            f"{', '.join(FEATURES)}; got {have}"
        )
    values = []
    for name in FEATURES:
        v = table[name]
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise RecordError(f"placement weights {str(path)!r}: {name} is {v!r}, not a number")
        values.append(float(v))
    provenance = data.get("provenance", {})
    if not isinstance(provenance, dict):
        raise RecordError(f"placement weights {str(path)!r}: 'provenance' must be an object")
    if added:
        provenance = {**provenance, "added_features": {f: ADDED_AT_ZERO for f in added}}
    return PlacementWeights(tuple(values), provenance)


class LinearPlacement(HeuristicPlacement):
    """Lowest ``weights . afterstate features`` over the stable positions (module docstring)."""

    name = "cem"
    key_is_score = True
    """Its key is a score whose differences mean something (the env's key margin feature)."""

    def __init__(
        self, weights: PlacementWeights | str | Path | None = None, name: str = "cem"
    ) -> None:
        """``weights``: the weights or their file (None: :data:`DEFAULT_WEIGHTS`); ``name``:
        the module's name in records (a shipped set's registered name)."""
        super().__init__()
        if weights is None:
            weights = DEFAULT_WEIGHTS
        if not isinstance(weights, PlacementWeights):
            weights = load_weights(weights)
        self.weights = weights
        self.name = name
        self._w = weights.array()

    def propose_array(self, bin: BinState, sizes) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``sx,sy,sz,x,y,z,rotated`` and keys, as :class:`HeuristicPlacement`."""
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        n = len(s)
        rows = np.zeros((n, 7), dtype=np.int64)
        keys = np.full(n, NO_PROPOSAL, dtype=np.int64)
        if n == 0:
            return rows, keys
        fx = np.ascontiguousarray(np.concatenate([s[:, 0], s[:, 1]]))
        fy = np.ascontiguousarray(np.concatenate([s[:, 1], s[:, 0]]))
        fz = np.ascontiguousarray(np.concatenate([s[:, 2], s[:, 2]]))
        h = np.ascontiguousarray(bin.heightmap, dtype=np.int64)
        score, bx, by, bz = linear_scan(h, int(bin.size[2]), fx, fy, fz, self._w)
        for i in range(n):
            r = n + i if score[n + i] < score[i] else i  # ties keep the unrotated size
            if not np.isfinite(score[r]):
                rows[i] = (*s[i], -1, -1, -1, 0)
                continue
            rows[i] = (fx[r], fy[r], fz[r], bx[r], by[r], bz[r], int(r >= n))
            keys[i] = int(round(score[r] * KEY_SCALE))
        return rows, keys

"""Value types of the packing env: its configuration, an executed placement, its action space."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from gymnasium import spaces

from step_sim.packing.costs import CostModel
from step_sim.packing.faces import FACES
from step_sim.packing.placement import PlacementModule


class FaceFilter(Protocol):
    """The faces an executing cell can carry an item by (the physics join's grip check,
    ``step_sim.bridge.face_filter``); the packing core only asks."""

    name: str
    """Recorded in the episode record's ``env`` block."""

    def allowed(self, item) -> frozenset[str]:
        """Faces of ``item`` (a :class:`~step_sim.packing.items.Item`) the cell can carry."""
        ...


@dataclass
class EnvConfig:
    """Configuration of :class:`PackingEnv`."""

    bin_size: tuple[int, int, int] = (10, 10, 10)
    """Bin (L, W, H) in grid cells."""
    buffer_size: int = 5
    """k: how many items are selectable at once."""
    n_ems: int = 80
    """EMS rows in the observation (extra EMS are dropped, missing ones zero padded)."""
    cost_model: str | CostModel = "assigned"
    """'assigned', 'table:<path>', a '.json' path, or a cost model object."""
    placement: str | PlacementModule = "heuristic"
    """Placement module name, or a PlacementModule object (records store its ``name``)."""
    item_low: int = 1
    """Smallest item dim."""
    item_high: int | None = None
    """Largest item dim (None: 5, or 6 with variable_share)."""
    variable_share: float | None = None
    """Share of 'variable' items for the variability study; None: plain uniform dims."""
    faces: tuple[str, ...] = FACES
    """Faces the robot may grasp; the others are always masked."""
    max_steps: int | None = None
    """Truncation guard (None: the bin volume, which no episode can exceed)."""
    face_features: bool = False
    """Add the observation ``face_features`` (5k, 2): hollow cells under and side contact
    of each item-face's proposed placement (step_sim.packing.candidate_features)."""
    face_filter: FaceFilter | None = None
    """The item-faces the executing cell can carry (None: every face of ``faces``): the
    others are masked, and an item with none left goes down the reject lane as it
    arrives (a ``"removed"`` entry, as :meth:`PackingEnv.divert`)."""


@dataclass(frozen=True)
class Placement:
    """One executed pick-and-place."""

    item: int
    face: str
    rotated: bool
    position: tuple[int, int, int]
    size: tuple[int, int, int]
    time_cost: float

    def to_json(self) -> dict:
        return {
            "item": self.item,
            "face": self.face,
            "rotated": self.rotated,
            "position": list(self.position),
            "size": list(self.size),
            "time_cost": self.time_cost,
        }


class MaskedDiscrete(spaces.Discrete):
    """Discrete whose unmasked ``sample()`` draws among the env's valid actions."""

    def __init__(self, n: int, env) -> None:
        super().__init__(n)
        self._env = env

    def sample(self, mask=None, probability=None):
        if mask is None and probability is None and self._env._mask is not None:
            if self._env._mask.any():
                mask = self._env._mask.astype(np.int8)
        return super().sample(mask=mask, probability=probability)

    def __deepcopy__(self, memo):
        return spaces.Discrete(self.n, start=self.start)

"""The packing env's actions: how an action names an item-face of the buffer, what the env
computes per action, and the action space.

Action ``a = slot * N_FACES + FACES.index(face)`` over a k-item buffer (``5k`` actions;
slots past the buffer's items are empty). Per action the env holds a row ``(sx, sy, sz,
x, y, z, rotated)``: the placed size after rotation and the proposed front-left-bottom
position (-1 where the size fits nowhere), from the placement module, and a time cost from
the cost model. Both are pure functions of the bin, the buffer and the env's modules; the
env (:mod:`step_sim.packing.env`) keeps the state and calls them on every refresh.
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from step_sim.packing.bin import BinState
from step_sim.packing.costs import CostModel
from step_sim.packing.faces import FACES, N_FACES
from step_sim.packing.items import Item
from step_sim.packing.placement import NO_PROPOSAL, PlacementModule


def propose_generic(placement: PlacementModule, bin: BinState, sizes) -> tuple:
    """Rows (size, FLB position, rotated) and keys per placed size from a placement module
    that only has ``propose`` (the built-in modules have a batched ``propose_array``).
    A size that fits nowhere gets position -1 and key :data:`NO_PROPOSAL`."""
    rows = np.zeros((len(sizes), 7), np.int64)
    keys = np.full(len(sizes), NO_PROPOSAL, np.int64)
    for u, size in enumerate(sizes):
        p = placement.propose(bin, size)
        if p is None:
            rows[u] = (*size, -1, -1, -1, 0)
        else:
            rows[u] = (*p.size, *p.position, p.rotated)
            keys[u] = p.key if p.key else u
    return rows, keys


class ActionCosts:
    """Time cost of every action of a buffer under one cost model.

    A position-dependent model (``position_dependent``, the default for a model that does
    not say) is asked per action with the proposed position; a position-free one once per
    distinct item (and belt slot, for a model with a ``slot`` term), cached across steps.
    """

    def __init__(self, cost_model: CostModel) -> None:
        self.cost_model = cost_model
        self.by_position = getattr(cost_model, "position_dependent", True)
        self.by_slot = getattr(cost_model, "slot", None) is not None
        self._per_item: dict[tuple, list[float]] = {}

    def __call__(self, buffer: list[Item], rows: np.ndarray, present: np.ndarray) -> np.ndarray:
        """Costs of the ``len(rows)`` actions; 0 where ``present`` is False (empty slots)."""
        cm = self.cost_model
        costs = np.zeros(len(rows))
        if self.by_position:
            for a in np.flatnonzero(present).tolist():
                slot, fi = divmod(a, N_FACES)
                r = rows[a]
                pos = (int(r[3]), int(r[4]), int(r[5])) if r[3] >= 0 else None
                costs[a] = cm.time_cost(buffer[slot], FACES[fi], bool(r[6]), pos, slot)
            return costs
        per_item = []
        for slot, item in enumerate(buffer):
            # all but the id (search streams reuse ids for other items)
            key = (item.dims, *item.surfaces.values(), slot if self.by_slot else None)
            c = self._per_item.get(key)
            if c is None:
                c = [cm.time_cost(item, f, False, None, slot) for f in FACES]
                self._per_item[key] = c
            per_item.extend(c)
        costs[: len(per_item)] = per_item
        return costs


class MaskedDiscrete(spaces.Discrete):
    """The env's action space: a Discrete whose unmasked ``sample()`` draws among the env's
    currently valid actions (its ``_mask``)."""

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

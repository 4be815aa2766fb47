"""step_sim.packing: the grid packing core (pure numpy; never imports mujoco or torch).

Public API: faces and the face mapping, items and seeded samplers, the bin state with its
height map and EMS, placement modules, cost models, the vector-reward gymnasium env
(registered as ``step_sim/Packing-v0``), and episode records.

Beyond the shared API contract (docs/design.md), deliberately:
* ``Proposal`` has a fourth field ``key`` (the placement module's score, lower is better;
  excluded from equality). Placement modules may add ``propose_array`` (vectorized); the
  env falls back to ``propose`` per distinct size otherwise.
* ``PackingEnv`` also has ``step_fast(a) -> (reward, done)`` (no observation, for search),
  ``proposal(a)``, ``proposal_keys``, ``time_cost(a)``, ``action_mask``, ``placements``,
  ``total_time``, ``sampler``/``swap_sampler``; ``action_space.sample()`` draws among the
  valid actions. Snapshots are reusable (restore any number of times).
* Policies carry ``faces`` (the faces they grasp); run them in an env with
  ``EnvConfig.faces = policy.faces`` so episodes end when none of *their* faces fits.
* numba is optional: compiled kernels for EMS and the placement scan when installed,
  identical numpy fallbacks otherwise (``STEP_SIM_NO_NUMBA=1`` forces the fallback).
"""

from __future__ import annotations

from step_sim import ENV_ID  # registered with gymnasium by the package import
from step_sim.packing.bin import BinState
from step_sim.packing.costs import AssignedCost, CostModel, TableCost, make_cost_model
from step_sim.packing.env import EnvConfig, PackingEnv, Placement
from step_sim.packing.faces import FACES, PRINCIPAL_FACES, face_index, placed_size
from step_sim.packing.items import Item, ItemSampler, check_item_fits, make_item
from step_sim.packing.placement import HeuristicPlacement, PlacementModule, Proposal
from step_sim.packing.placements import make_placement
from step_sim.packing.records import RECORD_SCHEMA, load_records, validate_record, write_record

__all__ = [
    "ENV_ID",
    "FACES",
    "PRINCIPAL_FACES",
    "RECORD_SCHEMA",
    "AssignedCost",
    "BinState",
    "CostModel",
    "EnvConfig",
    "HeuristicPlacement",
    "Item",
    "ItemSampler",
    "PackingEnv",
    "Placement",
    "PlacementModule",
    "Proposal",
    "TableCost",
    "check_item_fits",
    "face_index",
    "load_records",
    "make_cost_model",
    "make_item",
    "make_placement",
    "placed_size",
    "validate_record",
    "write_record",
]

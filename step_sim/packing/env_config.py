"""What a packing env is configured by (:class:`EnvConfig`) and the check every env runs
on its config before it builds anything (:func:`checked_config`)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from step_sim.errors import ConfigError, InvalidActionError, unknown_name
from step_sim.packing.bin import BinState
from step_sim.packing.costs import CostModel, CostModelSpec
from step_sim.packing.end_rules import EndRule, end_rule
from step_sim.packing.face_filter import FaceFilter, SlotFilter
from step_sim.packing.faces import FACES
from step_sim.packing.placement import PlacementModule


@dataclass
class EnvConfig:
    """Configuration of :class:`~step_sim.packing.env.PackingEnv`."""

    bin_size: tuple[int, int, int] = (10, 10, 10)
    """Bin (L, W, H) in grid cells (``step_sim.bins.BINS`` names the registered ones)."""
    keep_out: tuple = ()
    """Blocks ``((x0, y0, z0), (x1, y1, z1))`` of cells filled from the start (the cell
    cannot reach them; a fixed block stands there, ``step_sim.bins.GridBin.keep_out``):
    items may rest on them, none takes them. Not counted as packed volume."""
    block_top_min_y: int = 0
    """Fewest cells along y of a footprint that rests on a ``keep_out`` block's top (its
    footprint overlaps the block, its bottom at the block's top); narrower ones are
    proposed elsewhere (:mod:`step_sim.packing.block_tops`). 0: no limit (a physics
    episode takes its bin's, ``step_sim.bins.GridBin.block_top_min_y``)."""
    buffer_size: int = 5
    """k: how many items are selectable at once."""
    n_ems: int = 80
    """EMS rows in the observation (extra EMS are dropped, missing ones zero padded)."""
    cost_model: str | CostModelSpec | CostModel = "assigned"
    """A :class:`~step_sim.packing.costs.CostModelSpec`, its text ('assigned', 'table:<path>',
    a '.json' path), or a cost model object."""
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
    """Add the observation ``face_features`` (5k, 3): hollow cells under, side contact and
    key margin of each item-face's proposed placement (step_sim.packing.candidate_features)."""
    face_filter: FaceFilter | None = None
    """The item-faces the executing cell can carry (None: every face of ``faces``): the
    others are masked, and an item with none left goes down the reject lane as it
    arrives (a ``"removed"`` entry, as :meth:`PackingEnv.divert`)."""
    slot_filter: SlotFilter | None = None
    """The item-faces the executing cell can grasp from each belt slot (None: every face
    from every slot): the others are masked while the item stands in that slot."""
    end_rule: EndRule = EndRule.NONE_FITS
    """When the episode ends (:class:`~step_sim.packing.end_rules.EndRule`; its name is
    accepted too)."""


def checked_config(config: EnvConfig, overrides: dict) -> EnvConfig:
    """``config`` with ``overrides`` applied, its sizes and faces checked (a ConfigError
    naming the bad field, or the allowed names, before an env is built)."""
    names = {f.name for f in dataclasses.fields(EnvConfig)}
    for key in overrides:
        if key not in names:
            raise unknown_name("env option", key, names)
    cfg = dataclasses.replace(config, **overrides)
    cfg.bin_size = tuple(int(s) for s in cfg.bin_size)
    bin_ = BinState(cfg.bin_size)  # validates the size
    given = cfg.keep_out
    try:
        cfg.keep_out = tuple(
            (tuple(int(v) for v in lo), tuple(int(v) for v in hi)) for lo, hi in cfg.keep_out
        )
        for lo, hi in cfg.keep_out:
            bin_.block(lo, hi)
    except (TypeError, ValueError, InvalidActionError) as exc:
        raise ConfigError(
            f"keep_out {given!r} must be ((x0, y0, z0), (x1, y1, z1)) blocks inside "
            f"the bin {cfg.bin_size}: {exc}"
        ) from None
    if not isinstance(cfg.block_top_min_y, int | np.integer) or cfg.block_top_min_y < 0:
        raise ConfigError(
            f"block_top_min_y {cfg.block_top_min_y!r} must be a non-negative integer (cells)"
        )
    if not isinstance(cfg.buffer_size, int | np.integer) or cfg.buffer_size < 1:
        raise ConfigError(f"buffer_size {cfg.buffer_size!r} must be a positive integer")
    if cfg.n_ems < 1:
        raise ConfigError(f"n_ems {cfg.n_ems!r} must be a positive integer")
    cfg.end_rule = end_rule(cfg.end_rule)
    cfg.faces = tuple(cfg.faces)
    for f in cfg.faces:
        if f not in FACES:
            raise unknown_name("face", f, FACES)
    if not cfg.faces:
        raise ConfigError(f"faces must name at least one of {FACES}")
    return cfg

"""Value types of the packing env: its configuration (and its checks), an executed placement,
its observation and action spaces."""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from gymnasium import spaces

from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.bin import BinState
from step_sim.packing.candidate_features import OBS_FEATURES
from step_sim.packing.costs import CostModel, CostModelSpec
from step_sim.packing.faces import FACES
from step_sim.packing.placement import PlacementModule


class EndRule(enum.StrEnum):
    """When an episode ends (``EnvConfig.end_rule``)."""

    NONE_FITS = "none-fits"
    """No item-face in the buffer fits: a box that fits nowhere waits in the buffer while
    later ones keep filling gaps (the env as it has always been)."""
    HEAD_FITS_NOWHERE = "head-fits-nowhere"
    """The oldest item in the buffer (position 0, the head of the conveyor) has no
    feasible item-face, or nothing fits at all: a real cell cannot hold the head box
    forever, so the bin is closed."""


END_RULES = tuple(r.value for r in EndRule)
"""The end rules by name (``none-fits`` is the default)."""


def end_rule(value: str | EndRule) -> EndRule:
    """The :class:`EndRule` named ``value`` (an unknown name fails listing the rules)."""
    try:
        return EndRule(value)
    except ValueError:
        raise unknown_name("end rule", value, END_RULES) from None


class FaceFilter(Protocol):
    """The faces an executing cell can carry an item by (the physics join's grip check,
    ``step_sim.control.grip_check.CellGripFilter``); the packing core only asks."""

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
    end_rule: EndRule = EndRule.NONE_FITS
    """When the episode ends (:class:`EndRule`; its name is accepted too)."""


def checked_config(config: EnvConfig, overrides: dict) -> EnvConfig:
    """``config`` with ``overrides`` applied, its sizes and faces checked (a ConfigError
    naming the bad field, or the allowed names, before an env is built)."""
    names = {f.name for f in dataclasses.fields(EnvConfig)}
    for key in overrides:
        if key not in names:
            raise unknown_name("env option", key, names)
    cfg = dataclasses.replace(config, **overrides)
    cfg.bin_size = tuple(int(s) for s in cfg.bin_size)
    BinState(cfg.bin_size)  # validates the size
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


def observation_space(cfg: EnvConfig, n_actions: int) -> spaces.Dict:
    """The env's observation space (the module docstring of ``packing.env`` lists it)."""
    big = float(max(cfg.bin_size))
    n = n_actions
    extra = {}
    if cfg.face_features:
        extra["face_features"] = spaces.Box(0.0, np.inf, (n, len(OBS_FEATURES)), np.float32)
    return spaces.Dict(
        {
            **extra,
            "ems": spaces.Box(0.0, big, (cfg.n_ems, 6), np.float32),
            "ems_mask": spaces.Box(0, 1, (cfg.n_ems,), np.int8),
            "item_faces": spaces.Box(-1.0, big, (n, 7), np.float32),
            "time_costs": spaces.Box(0.0, np.finfo(np.float32).max, (n, 1), np.float32),
            "action_mask": spaces.Box(0, 1, (n,), np.int8),
            "item_mask": spaces.Box(0, 1, (n,), np.int8),
        }
    )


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

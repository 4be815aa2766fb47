"""The one ``--set key=value`` parser of every training config.

A training config is a dataclass; where it has network sizes they sit in a dataclass field
``model`` (STEP's :class:`~step_sim.rl.train_config.TrainConfig`, the placement learner's
:class:`~step_sim.rl.gopt_configs.GoptTrainConfig`), which ``model.<field>`` reaches. The
linear placement's :class:`~step_sim.packing.placement_cem.CemConfig` has none. The
text is converted to the field's current type (bool, int, float, a comma-separated tuple,
``none`` for an optional field). A malformed item, an unknown key or an unconvertible value
is a :class:`~step_sim.errors.ConfigError` that names it; an unknown key's error lists
every allowed key. A key the config derives from another (``DERIVED``, e.g. the placement
learner's ``model.faces`` from ``faces``) is refused with the key to set instead: setting
it would be overwritten silently.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

from step_sim.errors import ConfigError, unknown_name


def allowed_keys(cfg) -> list[str]:
    """Every key ``--set`` accepts for ``cfg``: its plain fields, then ``model.<field>``,
    less the keys the config derives itself (its ``DERIVED``)."""
    top = [f.name for f in dataclasses.fields(cfg) if not _nested(cfg, f.name)]
    model = getattr(cfg, "model", None)
    keys = top + ([f"model.{f.name}" for f in dataclasses.fields(model)] if model else [])
    return [k for k in keys if k not in _derived(cfg)]


def _derived(cfg) -> dict[str, str]:
    """Keys a config sets from another one (``DERIVED`` class attribute: key -> source)."""
    return dict(getattr(type(cfg), "DERIVED", {}))


def _nested(obj, name: str) -> bool:
    return dataclasses.is_dataclass(getattr(obj, name))


def apply_overrides(cfg, overrides: Iterable[str]):
    """Apply ``key=value`` strings (``model.<field>`` for the network) to ``cfg`` in place;
    returns ``cfg``."""
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"--set expects key=value, got {item!r}")
        key, text = item.split("=", 1)
        if key in _derived(cfg):
            source = _derived(cfg)[key]
            raise ConfigError(
                f"--set {key}: derived from {source!r} (now {getattr(cfg, source)!r}); "
                f"set {source} instead"
            )
        nested = key.startswith("model.") and getattr(cfg, "model", None) is not None
        target, name = (cfg.model, key[6:]) if nested else (cfg, key)
        fields = {f.name: f for f in dataclasses.fields(target) if not _nested(target, f.name)}
        if name not in fields:
            raise unknown_name("config key", key, allowed_keys(cfg))
        annotation = str(fields[name].type)
        setattr(target, name, _convert(text, getattr(target, name), key, annotation))
    return cfg


def _convert(text: str, current: object, key: str, annotation: str = "") -> object:
    try:
        if "None" in annotation and text.lower() in ("none", ""):
            return None
        if current is None and "tuple" not in annotation:  # an optional scalar (a path)
            return text
        if isinstance(current, bool):
            if text.lower() not in ("true", "false", "1", "0"):
                raise ValueError(text)
            return text.lower() in ("true", "1")
        if isinstance(current, int):
            return int(text)
        if isinstance(current, float):
            return float(text)
        if isinstance(current, tuple) or current is None:
            if text.lower() in ("none", ""):
                return None
            parts = [p for p in text.split(",") if p]
            if current and all(isinstance(c, int) and not isinstance(c, bool) for c in current):
                return tuple(int(p) for p in parts)  # sizes stay integers
            try:
                return tuple(float(p) for p in parts)
            except ValueError:
                return tuple(parts)
        return text
    except ValueError as exc:
        raise ConfigError(
            f"--set {key}={text!r}: cannot convert to {type(current).__name__}"
        ) from exc

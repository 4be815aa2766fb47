"""Range checks of the training configs: every numeric field of :class:`TrainConfig` and
:class:`ModelConfig` with its allowed range, and the named fields (faces, placement, cost
model, preference). A bad ``--set``, named config or checkpoint config fails in one line
that names the field and the range, before any work starts."""

from __future__ import annotations

from step_sim.checks import integer, number
from step_sim.errors import ConfigError, unknown_name
from step_sim.rl.train_config import ModelConfig, TrainConfig

# field -> (integer?, lo, hi, lo_open): every numeric field of the two configs, so a bad
# --set or a bad checkpoint config fails in one line before any work starts
_MODEL_RANGES = {
    "d_model": (True, 1, None, False),
    "n_blocks": (True, 1, None, False),
    "n_heads": (True, 1, None, False),
    "ffn_mult": (True, 1, None, False),
    "coord_scale": (False, 0, None, True),
    "time_scale": (False, 0, None, True),
    "face_features": (True, 0, 3, False),
}
ADVANTAGE_NORMS = ("scalarized", "per-objective")
"""The allowed ``advantage_norm`` values (step_sim.rl.moppo.ppo_loss)."""
_TRAIN_RANGES = {
    "seed": (True, 0, None, False),
    "buffer_size": (True, 1, None, False),
    "n_ems": (True, 1, None, False),
    "n_preferences": (True, 2, None, False),
    "pref_focus": (False, 0, 1, False),
    "pref_focus_low": (False, 0, 1, False),
    "num_envs": (True, 1, None, False),
    "workers": (True, 0, None, False),
    "sgd_threads": (True, 1, None, False),
    "rollout_threads": (True, 1, None, False),
    "bc_updates": (True, 0, None, False),
    "bc_steps": (True, 1, None, False),
    "bc_lr": (False, 0, None, True),
    "bc_beta_decay": (False, 0, 1, False),
    "bc_epochs": (True, 1, None, False),
    "teacher_horizon": (True, 0, None, False),
    "teacher_waste_weight": (False, 0, None, False),
    "teacher_contact_weight": (False, 0, None, False),
    "teacher_key_unit": (False, 0, None, False),
    "ppo_updates": (True, 0, None, False),
    "rollout_steps": (True, 1, None, False),
    "batch_size": (True, 1, None, False),
    "critic_warmup": (True, 0, None, False),
    "anchor_coef": (False, 0, None, False),
    "anchor_decay": (False, 0, 1, True),
    "ppo_epochs": (True, 1, None, False),
    "lr": (False, 0, None, True),
    "gamma": (False, 0, 1, False),
    "gae_lambda": (False, 0, 1, False),
    "clip": (False, 0, None, True),
    "value_coef": (False, 0, None, False),
    "entropy_coef": (False, 0, None, False),
    "max_grad_norm": (False, 0, None, True),
    "time_value_scale": (False, 0, None, False),
    "checkpoint_every": (True, 1, None, False),
    "log_every": (True, 1, None, False),
    "keep_every": (True, 0, None, False),
}


def _check_fields(obj, ranges: dict, prefix: str) -> None:
    for name, (is_int, lo, hi, lo_open) in ranges.items():
        value, field_name = getattr(obj, name), f"config field {prefix}{name}"
        if is_int:
            integer(value, field_name, lo, hi)
        else:
            number(value, field_name, lo, hi, lo_open=lo_open)


def check_config(cfg: TrainConfig) -> TrainConfig:
    """Range-check every field of ``cfg`` (one-line ConfigError naming the field)."""
    from step_sim.packing.faces import FACES
    from step_sim.packing.placement import PLACEMENTS

    if not isinstance(cfg.model, ModelConfig):
        raise ConfigError(f"config field model must be a ModelConfig, got {cfg.model!r}")
    _check_fields(cfg.model, _MODEL_RANGES, "model.")
    if cfg.model.d_model % cfg.model.n_heads:
        raise ConfigError(
            f"config field model.d_model {cfg.model.d_model} must be a multiple of "
            f"model.n_heads {cfg.model.n_heads}"
        )
    _check_fields(cfg, _TRAIN_RANGES, "")
    if (
        not cfg.faces
        or any(f not in FACES for f in cfg.faces)
        or len(set(cfg.faces)) != len(cfg.faces)
    ):
        raise ConfigError(f"config field faces {cfg.faces!r} must be distinct names from {FACES}")
    if cfg.placement not in PLACEMENTS:
        raise unknown_name("config field placement", cfg.placement, PLACEMENTS)
    from step_sim.packing.env_types import END_RULES

    if cfg.end_rule not in END_RULES:
        raise unknown_name("config field end_rule", cfg.end_rule, END_RULES)
    if cfg.teacher_key_unit > 0 and (
        cfg.teacher_horizon != 0 or not cfg.placement.startswith("cem")
    ):
        raise ConfigError(
            f"config field teacher_key_unit {cfg.teacher_key_unit} needs teacher_horizon 0 "
            f"(got {cfg.teacher_horizon}) and a cem placement (got {cfg.placement!r})"
        )
    if cfg.advantage_norm not in ADVANTAGE_NORMS:
        raise unknown_name("config field advantage_norm", cfg.advantage_norm, ADVANTAGE_NORMS)
    if not isinstance(cfg.cost_model, str) or not cfg.cost_model:
        raise ConfigError(
            f"config field cost_model {cfg.cost_model!r} must be 'assigned' or a table path"
        )
    if cfg.fixed_preference is not None:
        from step_sim.packing.preference import check_preference

        check_preference(cfg.fixed_preference, "config field fixed_preference")
    if cfg.init_checkpoint is not None and not isinstance(cfg.init_checkpoint, str):
        raise ConfigError(f"config field init_checkpoint {cfg.init_checkpoint!r} must be a path")
    return cfg

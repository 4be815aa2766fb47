"""The STEP learner's config: `ModelConfig` sizes the Transformer-Select network,
`TrainConfig` holds the env, the recipe (behaviour-cloning warm start + MOPPO) and the
bookkeeping, and :func:`check_config` range-checks every field of both. A config
round-trips through plain dicts (checkpoints and run directories store it so) and is
checked on the way in, so a bad ``--set``, named config or checkpoint config fails in one
line that names the field and its range before any work starts. The named experiments
built from these types are in :mod:`step_sim.rl.configs`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from step_sim.cartons import FACES
from step_sim.checks import integer, number
from step_sim.errors import ConfigError, unknown_name


@dataclass
class ModelConfig:
    """Transformer-Select sizes (paper: d 128, 3 blocks, 80 EMS)."""

    d_model: int = 64
    """Token width of EMS and item-face embeddings."""
    n_blocks: int = 2
    """Stacked Transformer-Select blocks (EMS self-attn, item self-attn, cross-attn, FFN)."""
    n_heads: int = 4
    """Attention heads per attention layer."""
    ffn_mult: int = 2
    """FFN hidden width as a multiple of d_model."""
    coord_scale: float = 10.0
    """Divides EMS / size / position inputs (the bin's largest side) to keep them ~[0, 1]."""
    time_scale: float = 7.0
    """Divides the raw time cost input (the cost model's `scale`)."""
    face_features: int = 0
    """Per item-face placement features appended to the item tokens, the first this many
    of the env's ``face_features`` (0: none, the paper's 7-D units; 2: hollow cells and side
    contact; 3: and the key margin; step_sim.packing.candidate_features)."""


@dataclass
class TrainConfig:
    """One training experiment: env, recipe and bookkeeping."""

    model: ModelConfig = field(default_factory=ModelConfig)
    """Network sizes."""
    seed: int = 0
    """Root seed; every generator (envs, preferences, torch) is spawned from it."""
    buffer_size: int = 5
    """Items visible in the buffer (k); the network itself runs any k."""
    n_ems: int = 30
    """EMS tokens kept in the observation (paper: 80; 30 is enough on a 10^3 grid and 2.5x cheaper)."""
    cost_model: str = "assigned"
    """Cost model name or table path passed to the env."""
    faces: tuple[str, ...] = FACES
    """Allowed grasp faces (baselines restrict them)."""
    placement: str = "heuristic"
    """Placement module of the training env (heuristic | contact); evaluation defaults to it."""
    bin: str = "paper"
    """The packing bin of the training envs (``step_sim.bins.BINS``: ``paper``, the paper's
    10 x 10 x 10, or ``whole``, the physical cell's 11 x 14 x 10 with its keep-out)."""
    end_rule: str = "none-fits"
    """When a training episode ends (``packing.end_rules.END_RULES``): ``none-fits`` or
    ``head-fits-nowhere``."""
    init_checkpoint: str | None = None
    """Start from these weights (a policy.pt with the same model config) instead of random ones."""
    fixed_preference: tuple[float, float] | None = None
    """If set, every episode uses this w instead of sampling one of the 50 (baselines)."""
    n_preferences: int = 50
    """Size of the uniform preference set on the 2-simplex (paper: 50)."""
    pref_focus: float = 0.0
    """Probability of drawing w_space from [pref_focus_low, 1] instead (see PreferenceSampler)."""
    pref_focus_low: float = 0.85
    """Lower end of the focused w_space range."""
    num_envs: int = 32
    """Parallel environments (split across `workers` processes)."""
    workers: int = 2
    """Env worker processes; 0 runs the envs in the training process."""
    sgd_threads: int = 2
    """Torch threads of the SGD passes (BC and MOPPO). The env workers idle meanwhile, so 2
    on 2 cores costs the collection nothing (``step-sim bench policy``'s training rows:
    MOPPO 1.4x faster than with 1). Float sums then differ from a 1-thread run: a resumed
    run replays bit for bit only with the same value."""
    rollout_threads: int = 2
    """Torch threads of the policy's forward passes while collecting (the workers wait for
    its actions meanwhile; another 1.08x in the same rows). Like ``sgd_threads``, part of
    what a resumed run must match."""
    # behaviour-cloning warm start (our deviation from the paper: see docs in train.py)
    bc_updates: int = 0
    """Number of DAgger/BC updates before MOPPO (0 = no warm start)."""
    bc_steps: int = 4
    """Env steps per env per BC collect."""
    bc_lr: float = 1e-3
    """Adam learning rate during behaviour cloning."""
    bc_beta_decay: float = 0.9
    """Share of teacher-driven steps decays by this factor per BC update (DAgger mixing)."""
    bc_epochs: int = 4
    """Passes over each BC batch."""
    teacher_horizon: int = 0
    """Lookahead depth of the teacher (0 = immediate score only, 1 = + best next-step score)."""
    teacher_waste_weight: float = 3.0
    """Hollow cells under an item count this many times their volume against the teacher's
    space score (step_sim.rl.teacher: 3 suits the heuristic placement, 1 the contact one)."""
    teacher_see_next: bool = True
    """Whether the teacher's lookahead sees the item that arrives after its step (privileged:
    the student never sees it, so those labels depend on something it cannot observe)."""
    teacher_contact_weight: float = 0.0
    """Side contact counts this many times its volume share in the teacher's space score
    (step_sim.rl.teacher.CONTACT_WEIGHT; 0 in the step-cpu / step-contact runs)."""
    teacher_key_unit: float = 0.0
    """> 0: the teacher's space score is minus the placement module's key over this many
    units (step_sim.rl.teacher.KEY_UNIT; needs teacher_horizon 0 and a ``cem*`` placement,
    whose key is a learned score); 0: the volume, waste and contact terms."""
    # MOPPO (paper defaults)
    ppo_updates: int = 0
    """Number of MOPPO updates (each = one collect + epochs of minibatch SGD)."""
    rollout_steps: int = 3
    """Env steps per env per collect; GAE bootstraps from the critic after them (paper: 3)."""
    batch_size: int = 128
    """Minibatch size (paper: 128)."""
    critic_warmup: int = 0
    """First MOPPO updates that train only the critic (after BC the critic is untrained)."""
    anchor_coef: float = 0.0
    """> 0: MOPPO's policy loss adds this times KL(anchor || policy), the anchor being the
    network as MOPPO's first update found it (after BC, or ``init_checkpoint``'s weights),
    so the fine-tune stays near the imitation start while the critic is still poor."""
    advantage_norm: str = "scalarized"
    """How MOPPO normalizes a minibatch's advantages: ``scalarized`` (the scalar w^T A,
    the paper's) or ``per-objective`` (each objective's advantage first, so neither
    objective's scale dominates the minibatch the preferences share; then the scalar)."""
    anchor_decay: float = 1.0
    """The anchor's coefficient is multiplied by this once per MOPPO update after the
    critic warm-up (1: constant)."""
    ppo_epochs: int = 2
    """SGD passes over each collected batch."""
    lr: float = 3e-5
    """Adam learning rate for MOPPO (paper: 3e-5)."""
    gamma: float = 1.0
    """Discount (paper: 1)."""
    gae_lambda: float = 0.97
    """GAE lambda (paper: 0.97)."""
    clip: float = 0.3
    """PPO ratio clip epsilon (paper: 0.3)."""
    value_coef: float = 0.5
    """Value-loss coefficient c1 (paper: 0.5)."""
    entropy_coef: float = 0.001
    """Entropy bonus coefficient c2 (paper: 0.001)."""
    max_grad_norm: float = 0.5
    """Gradient clipping norm."""
    time_value_scale: float = 0.1
    """Multiplies the time objective inside the value loss only (its return is ~10x the space one)."""
    # bookkeeping
    checkpoint_every: int = 20
    """Write a checkpoint every this many updates (BC and PPO counted together)."""
    log_every: int = 1
    """Append a CSV log row every this many updates."""
    keep_every: int = 0
    """Also keep ``policy_<update>.pt`` every this many updates (0 = only the latest):
    snapshots for learning curves and for stepping back from a late divergence."""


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
    from step_sim.packing.placements import PLACEMENTS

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
    from step_sim.bins import BINS
    from step_sim.packing.end_rules import END_RULES

    if cfg.bin not in BINS:
        raise unknown_name("config field bin", cfg.bin, BINS)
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


def config_to_dict(cfg: TrainConfig) -> dict:
    return dataclasses.asdict(cfg)


def config_from_dict(data: dict) -> TrainConfig:
    """The config a dict describes, range-checked (ConfigError names the bad field)."""
    if not isinstance(data, dict) or not isinstance(data.get("model"), dict):
        raise ConfigError(f"a config must be a dict with a dict 'model', got {type(data).__name__}")
    data = dict(data)
    try:
        model = ModelConfig(**data.pop("model"))
        for key in ("faces", "fixed_preference"):
            if isinstance(data.get(key), list):
                data[key] = tuple(data[key])
        cfg = TrainConfig(model=model, **data)
    except TypeError as exc:  # an unknown or missing field
        raise ConfigError(f"config does not match TrainConfig: {exc}") from None
    return check_config(cfg)

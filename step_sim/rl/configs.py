"""Experiment configs for the STEP learner: one dataclass instance per named experiment.

`ModelConfig` sizes the Transformer-Select network; `TrainConfig` holds the env, the
recipe (behaviour-cloning warm start + MOPPO) and the bookkeeping. Named configs live in
:data:`CONFIGS`; the CLI picks one with ``--config NAME`` and patches it with
``--set key=value`` (dotted ``model.d_model=64`` for the network). Parsing happens only
in the CLI (:func:`step_sim.rl.overrides.apply_overrides`, re-exported here), never inside
training code.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from step_sim.errors import ConfigError, unknown_name
from step_sim.rl.overrides import apply_overrides

__all__ = [
    "CONFIGS", "ModelConfig", "TrainConfig", "apply_overrides", "config_from_dict",
    "config_to_dict", "get_config",
]  # fmt: skip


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
    """Per item-face placement features appended to the item tokens (0: none, the paper's
    7-D units; 2: hollow cells and side contact, step_sim.packing.candidate_features)."""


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
    faces: tuple[str, ...] = ("top", "front", "back", "left", "right")
    """Allowed grasp faces (baselines restrict them)."""
    placement: str = "heuristic"
    """Placement module of the training env (heuristic | contact); evaluation defaults to it."""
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
    sgd_threads: int = 1
    """Torch threads of the SGD passes (BC and MOPPO). The env workers idle meanwhile, so 2
    on 2 cores costs the collection nothing (MOPPO updates 1.3x faster, measured by
    ``step-sim bench policy``). Float sums then differ from a 1-thread run: a resumed run
    replays bit for bit only with the same value."""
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
    # MOPPO (paper defaults)
    ppo_updates: int = 0
    """Number of MOPPO updates (each = one collect + epochs of minibatch SGD)."""
    rollout_steps: int = 3
    """Env steps per env per collect; GAE bootstraps from the critic after them (paper: 3)."""
    batch_size: int = 128
    """Minibatch size (paper: 128)."""
    critic_warmup: int = 0
    """First MOPPO updates that train only the critic (after BC the critic is untrained)."""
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


def _paper() -> TrainConfig:
    return TrainConfig(
        model=ModelConfig(d_model=128, n_blocks=3, n_heads=4, ffn_mult=2),
        n_ems=80,
        num_envs=43,
        ppo_updates=20000,
    )


def _step_cpu() -> TrainConfig:
    """The shipped STEP recipe: BC from the immediate-score teacher, then MOPPO.

    (The shipped run used teacher_horizon=1 and bc_steps=4 for its first 70 updates, then
    was resumed with these values, which are ~10x cheaper per label.)"""
    return TrainConfig(
        pref_focus=0.5,
        bc_updates=400,
        bc_steps=8,
        teacher_horizon=0,
        ppo_updates=500,
        lr=3e-5,
        critic_warmup=100,
        checkpoint_every=10,
    )


def _step_contact() -> TrainConfig:
    """STEP on the `contact` placement: DAgger from the one-step lookahead teacher (waste
    weight 1, tuned for that placement), starting from the shipped heuristic-placement
    weights. The teacher on the contact placement (waste weight 3) packed k = 5 to
    90.3 / 52.7 at w = 0.97 on the 100 evaluation episodes, above the paper's STEP-5."""
    cfg = _step_cpu()
    cfg.placement = "contact"
    cfg.init_checkpoint = "assets/checkpoints/ablation/step_cpu_heuristic.pt"
    cfg.teacher_horizon, cfg.teacher_waste_weight = 1, 1.0
    # bc_lr 1e-3 (the step-cpu value) diverged here after ~160 updates (BC loss 0.4 -> 11)
    cfg.bc_updates, cfg.bc_steps, cfg.bc_beta_decay, cfg.bc_lr = 250, 8, 0.98, 3e-4
    cfg.keep_every = 25
    cfg.ppo_updates, cfg.critic_warmup = 0, 0
    return cfg


def _step_lookahead() -> TrainConfig:
    """step-contact continued by DAgger from the ``lookahead`` search: no privileged item
    (the step-contact teacher saw the next arrival, which the student never observes) and a
    side-contact term (teacher.CONTACT_WEIGHT), which moved the search's own front past the
    paper's STEP-3 and STEP-5 rows on tuning episodes. Its preferences that matter sit lower
    (w_space 0.85-0.93), hence the wider focus range."""
    cfg = _step_contact()
    cfg.init_checkpoint = "assets/checkpoints/ablation/step_contact_bc.pt"
    cfg.teacher_see_next, cfg.teacher_contact_weight = False, 3.0
    cfg.pref_focus_low = 0.75
    return cfg


def _step_features() -> TrainConfig:
    """step-lookahead with the placement features (hollow cells, side contact) in the
    item-face tokens: the two terms the teacher scores first, which the network could only
    infer from EMS boxes. Starts from the shipped weights, widened with zero columns."""
    cfg = _step_lookahead()
    cfg.model.face_features = 2
    return cfg


MEASURED_TABLE = "assets/costs/measured.json"
"""The calibrated cost table (seconds) that step-measured trains on."""


def _step_measured() -> TrainConfig:
    """The shipped recipe (step-features: DAgger from the non-privileged lookahead search
    with face features) on the measured cost table, in seconds, starting from the shipped
    assigned-cost weights. The time input is normalised by the table's scale instead of the
    assigned 7 units. Re-train after a recalibration the same way, starting from the
    previous measured weights: ``--set init_checkpoint=assets/checkpoints/step_measured_k5.pt``."""
    from step_sim.errors import StepSimError
    from step_sim.packing.costs import make_cost_model

    cfg = _step_features()
    cfg.cost_model = MEASURED_TABLE
    cfg.init_checkpoint = "assets/checkpoints/step_k5.pt"
    try:
        cfg.model.time_scale = float(make_cost_model(MEASURED_TABLE).scale)
    except StepSimError:
        pass  # run from elsewhere: the CLI reports the missing table before training
    return cfg


SLOT_TABLE = "assets/costs/measured_slot.json"
"""The calibrated table with its conveyor-slot term (``step-sim calibrate --slots-for``)."""


def _step_measured_slot() -> TrainConfig:
    """step-measured continued on the table with the slot term, at the belt's k = 3 (a
    buffer position is a belt slot only up to the belt's three), from the shipped
    measured-cost weights; the time input keeps their scale."""
    cfg = _step_measured()
    cfg.cost_model, cfg.buffer_size = SLOT_TABLE, 3
    cfg.init_checkpoint = "assets/checkpoints/step_measured_k5.pt"
    cfg.bc_updates = 60
    return cfg


HEIGHT_TABLE = "assets/costs/measured_height.json"
"""The slot table with its target-height term, fitted on closed-loop episodes of seeds 0
and 1 (``step-sim calibrate --height-for``)."""


def _step_measured_height() -> TrainConfig:
    """step-measured-slot continued on the table with the target-height term (the same
    recipe and k = 3, from its weights)."""
    cfg = _step_measured_slot()
    cfg.cost_model = HEIGHT_TABLE
    cfg.init_checkpoint = "assets/checkpoints/step_measured_slot_k3.pt"
    return cfg


def _paper_bc() -> TrainConfig:
    """Ablation: the paper-sized network with the same BC warm start."""
    cfg = _step_cpu()
    cfg.model = _paper().model
    cfg.n_ems = 80
    return cfg


def _tiny() -> TrainConfig:
    """Seconds-long config used by the tests."""
    return TrainConfig(
        model=ModelConfig(d_model=16, n_blocks=1, n_heads=2, ffn_mult=2),
        n_ems=10,
        buffer_size=2,
        num_envs=4,
        workers=0,
        ppo_updates=4,
        batch_size=8,
        checkpoint_every=2,
    )


def _baseline(faces: tuple[str, ...], w: tuple[float, float], k: int) -> TrainConfig:
    """Same network and recipe at a fixed preference; BC only (CPU budget), fewer updates."""
    cfg = _step_cpu()
    cfg.faces, cfg.fixed_preference, cfg.buffer_size = faces, w, k
    cfg.bc_updates, cfg.ppo_updates, cfg.workers = 150, 0, 1
    return cfg


# Reorient baselines use three principal faces (top / front / side) x 2 rotations, as in the paper.
CONFIGS = {
    "paper": _paper,
    "step-cpu": _step_cpu,
    "step-contact": _step_contact,
    "step-lookahead": _step_lookahead,
    "step-features": _step_features,
    "step-ppo-only": lambda: dataclasses.replace(
        _step_cpu(), bc_updates=0, critic_warmup=0, ppo_updates=3000
    ),
    "step-measured": _step_measured,
    "step-measured-slot": _step_measured_slot,
    "step-measured-height": _step_measured_height,
    "paper-bc": _paper_bc,
    "tiny": _tiny,
    "top-face-space": lambda: _baseline(("top",), (1.0, 0.0), 1),
    "reorient-space": lambda: _baseline(("top", "front", "left"), (1.0, 0.0), 5),
    "reorient-time": lambda: _baseline(("top", "front", "left"), (0.0, 1.0), 1),
}


def get_config(name: str) -> TrainConfig:
    """A fresh copy of the named config."""
    if name not in CONFIGS:
        from step_sim.rl.gopt_train import CONFIGS as PLACEMENT_CONFIGS

        raise unknown_name("train config", name, [*CONFIGS, *PLACEMENT_CONFIGS])
    return CONFIGS[name]()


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
    from step_sim.rl.config_checks import check_config

    return check_config(cfg)

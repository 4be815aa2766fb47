"""The named experiments of the STEP learner: one :class:`TrainConfig` per name.

The types and their checks are :mod:`step_sim.rl.train_config`. Named configs live in
:data:`CONFIGS`; the CLI picks one with ``--config NAME`` and patches it with
``--set key=value`` (dotted ``model.d_model=64`` for the network). Parsing happens only
in the CLI (:func:`step_sim.rl.overrides.apply_overrides`), never inside training code.
"""

from __future__ import annotations

import dataclasses

from step_sim.errors import unknown_name
from step_sim.rl.train_config import ModelConfig, TrainConfig

__all__ = ["CONFIGS", "get_config"]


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
    """The step-features recipe (DAgger from the non-privileged lookahead search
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


def _step_measured_slot_whole() -> TrainConfig:
    """step-measured-slot continued on the whole bin (``step_sim.bins``: 11 x 14 x 10 with
    its keep-out), the physical tasks' grid (the same recipe and k = 3, from its weights):
    the shipped network transfers only in part (``experiments/whole_bin_transfer.py``). A
    whole-bin observation holds more EMS, so 40 tokens are kept instead of 30."""
    cfg = _step_measured_slot()
    cfg.bin = "whole"
    cfg.n_ems = 40
    cfg.init_checkpoint = "assets/checkpoints/step_measured_slot_k3.pt"
    return cfg


WHOLE_TABLE = "assets/costs/measured_slot_whole.json"
"""The table measured with the whole bin's targets, slot term included (``step-sim
calibrate --bin whole --slot-boxes 16``): the paper grid's table prices its nearer
targets, and top faces there 3 s under what the whole bin's episodes measure."""


def _step_measured_whole_table() -> TrainConfig:
    """step-measured-slot-whole continued on the table measured in the whole bin (the same
    recipe, k = 3 and 40 EMS tokens, from its weights; the time input keeps their scale)."""
    cfg = _step_measured_slot_whole()
    cfg.cost_model = WHOLE_TABLE
    cfg.init_checkpoint = "assets/checkpoints/step_measured_slot_whole_k3.pt"
    return cfg


def _step_cem() -> TrainConfig:
    """The step-features recipe on the CEM-learned placement (``cem``), from the
    shipped weights, which saw only the contact module's proposals."""
    cfg = _step_features()
    cfg.placement = "cem"
    cfg.init_checkpoint = "assets/checkpoints/step_k5.pt"
    cfg.bc_updates = 60
    return cfg


def _step_cem_k1() -> TrainConfig:
    """step-cem continued at k = 1 on ``cem-fits`` by DAgger from the key teacher
    (teacher.KEY_UNIT): at one item the face is the only choice, and the lookahead teacher's
    volume score chooses it worse than the placement's learned score (on tuning episodes the
    key teacher on ``cem`` reaches 83.3 / 59.5 and 80.6 / 51.4; the lookahead-taught student
    79.1 / 48.2 at most). The network still runs any k."""
    cfg = _step_cem()
    cfg.placement = "cem-fits"
    cfg.init_checkpoint = "assets/checkpoints/step_cem_k5.pt"
    cfg.buffer_size = 1
    cfg.teacher_horizon, cfg.teacher_key_unit = 0, 400.0
    cfg.bc_updates = 120
    return cfg


def _step_cem_k1_margin() -> TrainConfig:
    """step-cem-k1 continued with the key margin as a third face feature (the student reads
    the score its teacher ranks faces by), from ``step_cemfits_k1.pt`` widened by a zero
    column."""
    cfg = _step_cem_k1()
    cfg.model.face_features = 3
    cfg.init_checkpoint = "assets/checkpoints/step_cemfits_k1.pt"
    return cfg


def _step_moppo_k1() -> TrainConfig:
    """MOPPO at k = 1 from the shipped imitation (``step_margin_k1.pt``, cem-fits): a
    critic warm-up, then the paper's PPO settings with a KL anchor to the start that
    decays (issue #12: RL where the teacher is greedy in time, e.g. a face that keeps the
    bin open for later items)."""
    cfg = _step_cem_k1_margin()
    cfg.init_checkpoint = "assets/checkpoints/step_margin_k1.pt"
    cfg.bc_updates, cfg.ppo_updates, cfg.critic_warmup = 0, 3000, 100
    cfg.anchor_coef, cfg.anchor_decay = 1.0, 0.9995
    cfg.checkpoint_every, cfg.keep_every = 100, 500
    return cfg


def _step_moppo_head_k3() -> TrainConfig:
    """``step_moppo_k1.pt`` fine-tuned at k = 3 under the head-fits-nowhere end rule (the
    episode ends once the oldest buffer item fits nowhere: the rule whose ends match the
    paper's, ``experiments/results/end_rule.md``), by MOPPO with per-objective advantage
    normalization and no anchor, as that checkpoint was made."""
    cfg = _step_moppo_k1()
    cfg.init_checkpoint = "assets/checkpoints/step_moppo_k1.pt"
    cfg.buffer_size = 3
    cfg.end_rule = "head-fits-nowhere"
    cfg.advantage_norm, cfg.anchor_coef = "per-objective", 0.0
    cfg.ppo_updates = 1500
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
        sgd_threads=1,  # the suite runs two test processes on two cores
        rollout_threads=1,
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
    "step-measured-slot-whole": _step_measured_slot_whole,
    "step-measured-whole-table": _step_measured_whole_table,
    "step-cem": _step_cem,
    "step-cem-k1": _step_cem_k1,
    "step-cem-k1-margin": _step_cem_k1_margin,
    "step-moppo-k1": _step_moppo_k1,
    "step-moppo-head-k3": _step_moppo_head_k3,
    "paper-bc": _paper_bc,
    "tiny": _tiny,
    "top-face-space": lambda: _baseline(("top",), (1.0, 0.0), 1),
    "reorient-space": lambda: _baseline(("top", "front", "left"), (1.0, 0.0), 5),
    "reorient-time": lambda: _baseline(("top", "front", "left"), (0.0, 1.0), 1),
}


def get_config(name: str) -> TrainConfig:
    """A fresh copy of the named config."""
    if name not in CONFIGS:
        from step_sim.packing.placement_cem import CONFIGS as CEM_CONFIGS
        from step_sim.rl.gopt_configs import CONFIGS as PLACEMENT_CONFIGS

        raise unknown_name("train config", name, [*CONFIGS, *PLACEMENT_CONFIGS, *CEM_CONFIGS])
    return CONFIGS[name]()

"""The placement learner's config (:mod:`step_sim.rl.gopt_train`): its type and the named
runs built from it, patched by the one ``--set`` parser
(:func:`step_sim.rl.overrides.apply_overrides`), as STEP's configs
(:mod:`step_sim.rl.train_config`, :mod:`step_sim.rl.configs`)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from step_sim.rl.gopt import GoptConfig
from step_sim.rl.gopt_env import DEFAULT_BIN


@dataclass
class GoptTrainConfig:
    """One training run of the learned placement (defaults: the shipped checkpoint's run)."""

    DERIVED: ClassVar[dict[str, str]] = {"model.faces": "faces"}
    """Keys set from another field (``--set`` refuses them, naming the source)."""
    seed: int = 0
    """Root seed (env streams, initialization, sampling)."""
    model: GoptConfig = field(default_factory=GoptConfig)
    """Network size."""
    faces: str = "top"
    """Faces scored jointly, comma separated ('top': placement module; 'top,front,left':
    GOPT_var1). Sets ``model.faces``."""
    teacher: str = "contact"
    """Placement module imitated in the BC phase."""
    bc_episodes: int = 400
    """Teacher episodes collected for BC."""
    bc_epochs: int = 15
    """Passes over the BC data."""
    bc_lr: float = 1e-3
    """Adam learning rate of BC."""
    ppo_updates: int = 1000
    """PPO updates after BC (0: BC only)."""
    n_envs: int = 8
    """Envs stepped in lockstep per rollout."""
    rollout: int = 32
    """Steps per env per update."""
    epochs: int = 4
    """PPO epochs per update."""
    minibatch: int = 64
    """PPO minibatch size."""
    lr: float = 1e-4
    """Adam learning rate of PPO (small: fine-tuning the BC weights)."""
    clip: float = 0.2
    """PPO ratio clip."""
    gamma: float = 1.0
    """Discount (episodes are short and the objective is total volume)."""
    lam: float = 0.95
    """GAE lambda."""
    value_coef: float = 0.5
    """Value loss weight."""
    entropy_coef: float = 0.001
    """Entropy bonus weight."""
    reward_scale: float = 10.0
    """Rewards (volume / bin volume) are multiplied by this for the critic."""
    eval_episodes: int = 20
    """Greedy evaluation episodes (fixed seeds) logged every ``eval_every`` updates."""
    eval_every: int = 20
    """Updates between evaluations."""
    save_every: int = 10
    """Updates between checkpoints."""
    max_grad_norm: float = 0.5
    """Gradient clipping norm of PPO (BC clips at 1)."""
    max_minutes: float = 14.0
    """Stop (with a checkpoint) after this much process CPU time."""
    bin_size: tuple[int, int, int] = DEFAULT_BIN
    """Bin of the placement-only env, the teacher episodes and the evaluation (cells)."""


CONFIGS = {
    "gopt-placement": GoptTrainConfig,
    # the shipped GOPT_var1 run (experiments/results/placement_modules.md)
    "gopt-var1": lambda: GoptTrainConfig(
        faces="top,front,left", bc_episodes=300, bc_epochs=10, max_minutes=10.0
    ),
}
"""Named placement-learner configs (``step-sim train --config NAME``)."""

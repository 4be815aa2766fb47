"""The PPO core both learners configure: rollout collection, GAE, the clipped objective and
the minibatch update.

The STEP trainer (:mod:`step_sim.rl.train`, MOPPO on the preference-scalarized vector
advantage) and the placement learner (:mod:`step_sim.rl.gopt_train`, scalar volume
reward) differ only in their env, their network and how a minibatch becomes tensors. Each
gives the core

* three callables for :func:`collect_rollout`: ``act()`` samples actions at the current
  observations (actions, their log-probabilities, the critic's values), ``observe()``
  returns what to keep of the current observations, ``step(actions)`` advances the envs
  (rewards, dones); ``bootstrap()`` is the critic after the last step;
* :class:`PPOSettings`, read off its own config (whose field names stay as they were, so
  ``--set`` keys and stored configs are unchanged);
* a ``loss(idx)`` for :func:`ppo_epochs` that builds the minibatch's distribution and
  value loss and hands them to :func:`ppo_objective`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch

from step_sim.errors import ConfigError
from step_sim.rl.gae import vector_gae
from step_sim.rl.sgd import minibatch_epochs


@dataclass(frozen=True)
class PPOSettings:
    """The PPO hyperparameters a learner's config supplies."""

    clip: float
    """Ratio clip epsilon of the surrogate."""
    value_coef: float
    """Weight of the value loss."""
    entropy_coef: float
    """Weight of the entropy bonus (subtracted from the loss)."""
    epochs: int
    """SGD passes over each collected batch."""
    batch_size: int
    """Minibatch size (the last minibatch of a pass may be smaller)."""
    max_grad_norm: float
    """Gradient clipping norm."""
    gamma: float
    """Discount of the GAE."""
    lam: float
    """GAE lambda."""


def clipped_surrogate(logp, old_logp, adv, clip: float):
    """PPO's clipped policy loss ``-E[min(r A, clip(r, 1 - e, 1 + e) A)]`` and the ratio r
    (the one definition, for MOPPO and the placement learner)."""
    ratio = torch.exp(logp - old_logp)
    clipped = torch.clamp(ratio, 1 - clip, 1 + clip)
    return -torch.min(ratio * adv, clipped * adv).mean(), ratio


def ppo_objective(
    dist: torch.distributions.Categorical,
    actions: torch.Tensor,
    old_logp: torch.Tensor,
    adv: torch.Tensor,
    value_loss: torch.Tensor,
    s: PPOSettings,
    policy: bool = True,
) -> tuple[torch.Tensor, dict]:
    """``value_coef * value_loss + surrogate - entropy_coef * entropy`` of one minibatch
    (``adv`` already scalarized and normalized as the learner wants); ``policy=False``
    keeps only the value term (a critic warm-up). Returns (loss, stats)."""
    policy_loss, ratio = clipped_surrogate(dist.log_prob(actions), old_logp, adv, s.clip)
    entropy = dist.entropy().mean()
    loss = s.value_coef * value_loss
    if policy:
        loss = loss + policy_loss - s.entropy_coef * entropy
    stats = {
        "policy_loss": float(policy_loss.detach()),
        "value_loss": float(value_loss.detach()),
        "entropy": float(entropy.detach()),
        "clip_frac": float(((ratio.detach() - 1).abs() > s.clip).float().mean()),
    }
    return loss, stats


def mean_stats(stats: list[dict]) -> dict:
    """Per-key mean of the minibatch stats (empty: none ran)."""
    return {k: float(np.mean([s[k] for s in stats])) for k in stats[0]} if stats else {}


def ppo_epochs(
    net: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    n: int,
    s: PPOSettings,
    permute: Callable[[int], Sequence],
    loss: Callable[[Sequence], tuple[torch.Tensor, dict]],
) -> dict:
    """``s.epochs`` shuffled passes of minibatch SGD over ``n`` samples (order drawn by
    ``permute``, the learner's own generator); returns the mean minibatch stats."""
    return mean_stats(
        minibatch_epochs(net, optimizer, n, s.epochs, s.batch_size, permute, loss, s.max_grad_norm)
    )


@dataclass
class Rollout:
    """``T`` lockstep steps of ``n`` envs, step-major (sample ``t * n + j``)."""

    observed: list[Any]
    """What ``observe()`` returned before each step (T entries)."""
    actions: np.ndarray
    """(T, n) sampled actions."""
    logp: np.ndarray
    """(T, n) float32 behaviour log-probabilities."""
    advantages: np.ndarray
    """(T * n, ...) float32 GAE advantages (one column per objective, or none)."""
    returns: np.ndarray
    """(T * n, ...) float32 value targets (advantages + values)."""

    @property
    def size(self) -> int:
        return self.actions.size

    def flat_actions(self) -> np.ndarray:
        return self.actions.reshape(-1)

    def flat_logp(self) -> np.ndarray:
        return self.logp.reshape(-1)


def collect_rollout(
    steps: int,
    act: Callable[[], tuple[np.ndarray, np.ndarray, np.ndarray]],
    observe: Callable[[], Any],
    step: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
    bootstrap: Callable[[], np.ndarray],
    gamma: float,
    lam: float,
) -> Rollout:
    """Run ``steps`` lockstep steps (``act``, ``observe``, ``step`` in that order each step,
    then ``bootstrap``) and compute the GAE (:func:`step_sim.rl.gae.vector_gae`) in the
    dtype of the values ``act`` returns (float32 values stay float32 under numpy's scalar
    promotion; the placement learner's are float64)."""
    if steps < 1:
        raise ConfigError(f"a rollout needs steps >= 1, got {steps}")
    observed, acts, logps, vals, rews, dones = [], [], [], [], [], []
    for _ in range(steps):
        a, lp, v = act()
        observed.append(observe())
        acts.append(a)
        logps.append(lp)
        vals.append(v)
        r, d = step(a)
        rews.append(r)
        dones.append(d)
    adv, ret = vector_gae(
        np.stack(rews), np.stack(vals), np.stack(dones), np.asarray(bootstrap()), gamma, lam
    )
    n = steps * len(acts[0])
    return Rollout(
        observed,
        np.stack(acts),
        np.stack(logps).astype(np.float32),
        adv.reshape(n, *adv.shape[2:]),
        ret.reshape(n, *ret.shape[2:]),
    )

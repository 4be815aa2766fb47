"""MOPPO update: the PPO core's clipped objective (:mod:`step_sim.rl.ppo_core`) on the
preference-scalarized vector advantage, a vector (2-objective) value loss, an entropy
bonus; plus the behaviour-cloning loss used for the warm start."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch

from step_sim.rl.networks import StepNet, masked_distribution
from step_sim.rl.ppo_core import PPOSettings, mean_stats, ppo_epochs, ppo_objective
from step_sim.rl.sgd import minibatch_epochs


@dataclass
class Batch:
    """Flat training batch (numpy; converted per minibatch)."""

    obs: dict[str, np.ndarray]
    """Stacked observations, leading axis = sample."""
    preference: np.ndarray
    """(S, 2) preference each sample was collected under."""
    actions: np.ndarray
    """(S,) taken action (PPO) or teacher action (BC)."""
    logp: np.ndarray | None = None
    """(S,) behaviour log-probabilities (PPO)."""
    advantages: np.ndarray | None = None
    """(S, 2) vector advantages (PPO)."""
    returns: np.ndarray | None = None
    """(S, 2) vector value targets (PPO)."""
    targets: np.ndarray | None = None
    """(S, n_actions) int8 masks of the teacher's tied-best actions (BC)."""

    def __len__(self) -> int:
        return len(self.actions)

    def tensors(self, idx: np.ndarray) -> dict[str, torch.Tensor]:
        out = {k: torch.as_tensor(v[idx], dtype=torch.float32) for k, v in self.obs.items()}
        out["preference"] = torch.as_tensor(self.preference[idx], dtype=torch.float32)
        return out


def ppo_settings(cfg) -> PPOSettings:
    """The PPO core's settings from a :class:`~step_sim.rl.train_config.TrainConfig`."""
    return PPOSettings(
        clip=cfg.clip, value_coef=cfg.value_coef, entropy_coef=cfg.entropy_coef,
        epochs=cfg.ppo_epochs, batch_size=cfg.batch_size, max_grad_norm=cfg.max_grad_norm,
        gamma=cfg.gamma, lam=cfg.gae_lambda,
    )  # fmt: skip


def anchor_kl(anchor: StepNet, mb: dict, dist: torch.distributions.Categorical) -> torch.Tensor:
    """KL(anchor || policy) over each sample's feasible actions, averaged over the batch
    (the anchor: the policy MOPPO started from; no gradient flows into it)."""
    with torch.no_grad():
        start = masked_distribution(anchor(mb)[0])
    p = start.probs
    return torch.where(p > 0, p * (start.logits - dist.logits), torch.zeros_like(p)).sum(-1).mean()


def ppo_loss(net: StepNet, mb: dict, actions, old_logp, adv_vec, returns, cfg, policy=True,
             anchor: StepNet | None = None, anchor_coef: float = 0.0):  # fmt: skip
    """Returns (loss, stats). ``cfg`` is a TrainConfig; ``policy=False`` trains the critic only;
    ``anchor_coef > 0`` adds that times :func:`anchor_kl` to the policy's loss."""
    logits, values = net(mb)
    if cfg.advantage_norm == "per-objective" and len(adv_vec) > 1:
        adv_vec = (adv_vec - adv_vec.mean(0)) / (adv_vec.std(0) + 1e-8)
    adv = (adv_vec * mb["preference"]).sum(-1)  # scalarize: w^T A
    adv = (adv - adv.mean()) / (adv.std() + 1e-8) if len(adv) > 1 else adv
    scale = torch.tensor([1.0, cfg.time_value_scale])
    value_loss = (((values - returns) * scale) ** 2).sum(-1).mean()
    dist = masked_distribution(logits)
    loss, stats = ppo_objective(dist, actions, old_logp, adv, value_loss, ppo_settings(cfg), policy)
    if policy and anchor is not None and anchor_coef > 0:
        kl = anchor_kl(anchor, mb, dist)
        loss = loss + anchor_coef * kl
        stats["anchor_kl"] = float(kl.detach())
    return loss, stats


def ppo_update(net, optimizer, batch: Batch, cfg, rng: np.random.Generator, policy=True,
               anchor: StepNet | None = None, anchor_coef: float = 0.0) -> dict:  # fmt: skip
    """``cfg.ppo_epochs`` passes of minibatch SGD; returns the mean stats."""

    def loss(idx):
        return ppo_loss(
            net,
            batch.tensors(idx),
            torch.as_tensor(batch.actions[idx]),
            torch.as_tensor(batch.logp[idx]),
            torch.as_tensor(batch.advantages[idx]),
            torch.as_tensor(batch.returns[idx]),
            cfg,
            policy,
            anchor,
            anchor_coef,
        )

    return ppo_epochs(net, optimizer, len(batch), ppo_settings(cfg), rng.permutation, loss)


def bc_update(net, optimizer, batch: Batch, cfg, rng: np.random.Generator) -> dict:
    """Maximize the policy's probability of the teacher's tied-best set,
    -log sum_{a in best} pi(a), for ``cfg.bc_epochs`` passes."""

    def loss(idx):
        best = torch.as_tensor(batch.targets[idx]) > 0
        logits, _ = net(batch.tensors(idx))
        logp = masked_distribution(logits).logits
        value = -torch.logsumexp(logp.masked_fill(~best, float("-inf")), dim=1).mean()
        hit = best.gather(1, logits.argmax(-1, keepdim=True))
        return value, {"bc_loss": float(value.detach()), "bc_acc": float(hit.float().mean())}

    stats = minibatch_epochs(
        net, optimizer, len(batch), cfg.bc_epochs, cfg.batch_size, rng.permutation, loss, 1.0
    )
    return mean_stats(stats)

"""MOPPO's anchor: KL(start || policy) and a Trainer that keeps its start across a resume."""

import copy

import numpy as np
import pytest
import torch

from step_sim.rl.configs import get_config
from step_sim.rl.features import obs_to_tensors
from step_sim.rl.moppo import anchor_kl
from step_sim.rl.networks import StepNet, masked_distribution
from step_sim.rl.overrides import apply_overrides
from step_sim.rl.train import Trainer
from step_sim.rl.train_config import ModelConfig

from .helpers import assert_resume_replays


def test_anchor_kl_is_zero_at_the_start_positive_away_from_it_and_finite(obs_batch):
    torch.manual_seed(0)
    net = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2))
    mb = obs_to_tensors(*obs_batch)
    assert (mb["action_mask"] <= 0).any()  # masked actions are part of the case
    dist = masked_distribution(net(mb)[0])
    assert anchor_kl(net, mb, dist).item() == pytest.approx(0.0, abs=1e-6)
    other = copy.deepcopy(net)
    with torch.no_grad():
        other.actor_bias.weight.add_(5 * torch.randn_like(other.actor_bias.weight))
    kl = anchor_kl(other, mb, dist)
    assert torch.isfinite(kl) and kl.item() > 1e-2
    kl.backward()  # the gradient reaches the policy, not the anchor
    assert all(p.grad is None for p in other.parameters())


def test_the_anchor_is_the_start_of_moppo_and_survives_a_resume(tmp_path):
    cfg = apply_overrides(
        get_config("tiny"),
        ["bc_updates=1", "ppo_updates=3", "anchor_coef=0.5", "anchor_decay=0.9", "critic_warmup=1"],
    )
    a = Trainer(cfg, tmp_path / "a")
    a.run(progress=False, stop_after=1)  # BC only: no anchor yet
    assert a.anchor is None
    after_bc = {k: v.clone() for k, v in a.net.state_dict().items()}
    a.run(progress=False)
    a.close()
    for k, v in a.anchor.state_dict().items():
        assert torch.equal(v, after_bc[k]), k
    assert not all(torch.equal(v, after_bc[k]) for k, v in a.net.state_dict().items())

    assert_resume_replays(cfg, a, tmp_path / "b", stop_after=2)  # stopped inside MOPPO


def test_a_bad_anchor_setting_fails_before_work(tmp_path):
    from step_sim.errors import ConfigError

    for bad in ("anchor_coef=-1", "anchor_decay=0", "anchor_decay=1.5"):
        with pytest.raises(ConfigError, match="anchor_"):
            Trainer(apply_overrides(get_config("tiny"), [bad]), tmp_path / bad)
    assert not np.any([p.exists() and any(p.iterdir()) for p in tmp_path.iterdir()])


def test_per_objective_normalization_removes_each_objectives_scale(obs_batch):
    """With advantage_norm=per-objective, multiplying the time advantages by 100 leaves the
    loss as it was; with the paper's scalarized normalization it does not."""
    from step_sim.rl.moppo import ppo_loss

    torch.manual_seed(0)
    net = StepNet(ModelConfig(d_model=16, n_blocks=1, n_heads=2))
    mb = obs_to_tensors(*obs_batch)
    n = len(mb["preference"])
    with torch.no_grad():
        dist = masked_distribution(net(mb)[0])
        actions = dist.sample()
        gen = torch.Generator().manual_seed(1)
        old = dist.log_prob(actions) + 0.2 * torch.randn(n, generator=gen)
    adv = torch.randn(n, 2, generator=gen)
    returns = torch.zeros(n, 2)
    scaled = adv * torch.tensor([1.0, 100.0])
    for norm, invariant in (("per-objective", True), ("scalarized", False)):
        cfg = apply_overrides(get_config("tiny"), [f"advantage_norm={norm}"])
        _, a = ppo_loss(net, mb, actions, old, adv, returns, cfg)
        _, b = ppo_loss(net, mb, actions, old, scaled, returns, cfg)
        same = abs(a["policy_loss"] - b["policy_loss"]) < 1e-6
        assert same is invariant and abs(a["policy_loss"]) > 1e-3, (norm, a, b)

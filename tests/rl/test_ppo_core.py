"""The PPO core both learners configure (rl/ppo_core.py)."""

import numpy as np
import pytest
import torch

from step_sim.errors import ConfigError
from step_sim.rl.gae import vector_gae
from step_sim.rl.ppo_core import (
    PPOSettings,
    clipped_surrogate,
    collect_rollout,
    ppo_epochs,
    ppo_objective,
)

S = PPOSettings(
    clip=0.2, value_coef=0.5, entropy_coef=0.0, epochs=4, batch_size=8, max_grad_norm=10.0,
    gamma=0.9, lam=0.8,
)  # fmt: skip


class Toy(torch.nn.Module):
    """State-independent 4-way policy and a scalar critic on a 3-D input."""

    def __init__(self):
        super().__init__()
        self.pi = torch.nn.Linear(3, 4)
        self.v = torch.nn.Linear(3, 1)

    def forward(self, x):
        return self.pi(x), self.v(x).squeeze(-1)


def _toy_batch(n=32):
    g = torch.Generator().manual_seed(0)
    x = torch.randn(n, 3, generator=g)
    acts = torch.randint(0, 4, (n,), generator=g)
    adv = torch.where(acts == 2, 1.0, -0.5)  # action 2 is good, the others bad
    ret = torch.randn(n, generator=g)
    return x, acts, adv, ret


def _objective(net, x, acts, old_logp, adv, ret, policy=True):
    logits, v = net(x)
    dist = torch.distributions.Categorical(logits=logits)
    return ppo_objective(dist, acts, old_logp, adv, ((v - ret) ** 2).mean(), S, policy)


def test_update_reduces_the_clipped_loss_and_favours_the_good_action():
    torch.manual_seed(0)
    net = Toy()
    x, acts, adv, ret = _toy_batch()
    with torch.no_grad():
        old_logp = torch.distributions.Categorical(logits=net(x)[0]).log_prob(acts)
    before, _ = _objective(net, x, acts, old_logp, adv, ret)
    opt = torch.optim.Adam(net.parameters(), lr=0.05)
    rng = np.random.default_rng(0)

    def loss(idx):
        return _objective(net, x[idx], acts[idx], old_logp[idx], adv[idx], ret[idx])

    stats = ppo_epochs(net, opt, len(x), S, rng.permutation, loss)
    after, _ = _objective(net, x, acts, old_logp, adv, ret)
    assert float(after.detach()) < float(before.detach()) - 0.05
    assert set(stats) == {"policy_loss", "value_loss", "entropy", "clip_frac"}
    with torch.no_grad():
        p = torch.softmax(net(x)[0], -1).mean(0)
    assert int(p.argmax()) == 2


def test_surrogate_has_no_gradient_past_the_clip():
    logp = torch.tensor([0.5, -0.5], requires_grad=True)  # ratios e^0.5 and e^-0.5
    value, ratio = clipped_surrogate(logp, torch.zeros(2), torch.tensor([1.0, -1.0]), 0.2)
    value.backward()
    assert torch.equal(logp.grad, torch.zeros(2))  # both outside [0.8, 1.2] on the clipped side
    assert ratio.tolist() == pytest.approx([np.exp(0.5), np.exp(-0.5)])


def test_critic_only_objective_leaves_the_policy_alone():
    torch.manual_seed(1)
    net = Toy()
    x, acts, adv, ret = _toy_batch(8)
    loss, stats = _objective(net, x, acts, torch.zeros(8), adv, ret, policy=False)
    loss.backward()
    assert float(loss.detach()) == pytest.approx(S.value_coef * stats["value_loss"])
    assert net.pi.weight.grad is None or torch.count_nonzero(net.pi.weight.grad) == 0
    assert torch.count_nonzero(net.v.weight.grad) > 0


class Envs:
    """Two counters: reward = action + t; env 1's episode ends at step 1."""

    def __init__(self):
        self.t, self.log = 0, []

    def act(self):
        self.log.append("act")
        a = np.array([self.t, 2 * self.t])
        return a, np.full(2, -0.5 * self.t, np.float32), np.array([0.1, 0.2]) * self.t

    def observe(self):
        self.log.append("observe")
        return [f"s{self.t}a", f"s{self.t}b"]

    def step(self, a):
        self.log.append("step")
        r, d = a + self.t, np.array([0.0, float(self.t == 1)])
        self.t += 1
        return r.astype(np.float64), d


def test_collect_rollout_orders_calls_stacks_step_major_and_runs_gae():
    e = Envs()
    roll = collect_rollout(3, e.act, e.observe, e.step, lambda: np.array([5.0, 6.0]), 0.9, 0.8)
    assert e.log == ["act", "observe", "step"] * 3
    assert roll.observed == [["s0a", "s0b"], ["s1a", "s1b"], ["s2a", "s2b"]]
    assert roll.flat_actions().tolist() == [0, 0, 1, 2, 2, 4]
    assert roll.flat_logp().dtype == np.float32 and roll.flat_logp()[2] == -0.5
    r = np.array([[0, 0], [2, 3], [4, 6]], float)
    v = np.array([[0, 0], [0.1, 0.2], [0.2, 0.4]])
    d = np.array([[0, 0], [0, 1], [0, 0]], float)
    adv, ret = vector_gae(r, v, d, np.array([5.0, 6.0]), 0.9, 0.8)
    assert np.array_equal(roll.advantages, adv.reshape(6)) and roll.advantages.shape == (6,)
    assert np.array_equal(roll.returns, ret.reshape(6))
    # env 1 ended at step 1: its step-1 advantage is its reward minus its value, no bootstrap
    assert roll.advantages[3] == pytest.approx(3 - 0.2)


def test_collect_rollout_keeps_vector_objectives_and_refuses_no_steps():
    def act():
        return np.zeros(2, np.int64), np.zeros(2, np.float32), np.zeros((2, 2), np.float32)

    def step(a):
        return np.ones((2, 2), np.float32), np.zeros(2)

    roll = collect_rollout(4, act, lambda: None, step, lambda: np.zeros((2, 2)), 1.0, 1.0)
    assert roll.advantages.shape == (8, 2) and roll.returns.shape == (8, 2)
    assert roll.advantages[0].tolist() == [4.0, 4.0]  # four unit rewards to go, gamma 1
    with pytest.raises(ConfigError, match="steps >= 1"):
        collect_rollout(0, act, lambda: None, step, lambda: np.zeros((2, 2)), 1.0, 1.0)

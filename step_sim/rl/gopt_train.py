"""Training of the learned placement network: behaviour cloning warm start, then PPO.

Phase 1 (BC): roll out a teacher placement module (``contact`` by default) in the
placement-only env (top faces, one item, the config's ``bin_size`` (10x10x10 by default),
dims 1..5), label each state with the
candidate equal to the teacher's proposal (states whose proposal is not a candidate are
skipped, and counted), and fit the actor by cross-entropy and the critic on the teacher
episode's volume return-to-go. Phase 2 (PPO): clipped PPO on the volume reward, gamma 1,
GAE, from the BC weights. Checkpoints (atomic, with optimizer, RNG states and counters)
every ``save_every`` updates; ``--resume`` continues a killed run. Log: ``log.csv``.

What is the placement learner's own lives here: its env, network, BC data and minibatch
tensors. The rollout, GAE and PPO update are the shared core's
(:mod:`step_sim.rl.ppo_core`, configured by :func:`ppo_settings`), and so are the log and
checkpoint bookkeeping (:mod:`step_sim.rl.run_files`), as for STEP.

    step-sim train --config gopt-placement --out runs/gopt [--resume runs/gopt] [--set k=v ...]
"""

from __future__ import annotations

import dataclasses
import time
from pathlib import Path

import numpy as np
import torch

from step_sim.packing.bin import BinState
from step_sim.packing.faces import placed_size
from step_sim.packing.items import ItemSampler
from step_sim.packing.placements import make_placement
from step_sim.rl.gopt import GoptNet
from step_sim.rl.gopt_configs import GoptTrainConfig
from step_sim.rl.gopt_env import (
    DEFAULT_BIN,
    N_SLOTS,
    PlacementTrainEnv,
    candidates,
    stack_candidates,
)
from step_sim.rl.learned_placement import batch, load_gopt, save_gopt
from step_sim.rl.ppo_core import PPOSettings, Rollout, collect_rollout, ppo_epochs, ppo_objective
from step_sim.rl.run_files import CsvLog, checkpoint_due, restore_rngs, rng_states
from step_sim.rl.sgd import adam, minibatch_epochs

__all__ = ["LOG_FIELDS", "collect_bc", "greedy_utilization", "ppo_settings", "train"]


def ppo_settings(cfg: GoptTrainConfig) -> PPOSettings:
    """The PPO core's settings from a placement-learner config."""
    return PPOSettings(
        clip=cfg.clip, value_coef=cfg.value_coef, entropy_coef=cfg.entropy_coef,
        epochs=cfg.epochs, batch_size=cfg.minibatch, max_grad_norm=cfg.max_grad_norm,
        gamma=cfg.gamma, lam=cfg.lam,
    )  # fmt: skip


LOG_FIELDS = ["update", "cpu_minutes", "samples", "greedy_util", "train_util", "note"]
"""Columns of the placement learner's ``log.csv``."""


def _faces(cfg: GoptTrainConfig) -> tuple[str, ...]:
    return tuple(f.strip() for f in cfg.faces.split(","))


def greedy_utilization(
    net: GoptNet, seeds, n_ems: int, faces=("top",), bin_size=DEFAULT_BIN
) -> float:
    """Mean utilization of greedy episodes in the placement-only env."""
    utils = []
    for s in seeds:
        env = PlacementTrainEnv(n_ems=n_ems, faces=faces, bin_size=bin_size)
        c = env.reset(np.random.default_rng(s))
        while c is not None:
            with torch.inference_mode():
                logits, _ = net(*batch([c]))
            _, c = env.step(int(logits.argmax()))
        utils.append(env.bin.utilization)
    return float(np.mean(utils))


def teacher_utilization(name: str, seeds, bin_size=DEFAULT_BIN) -> float:
    """The same episodes placed by a registered module (unrestricted positions)."""
    mod, utils = make_placement(name), []
    for s in seeds:
        b = BinState(tuple(bin_size))
        sampler = ItemSampler(1, 5, rng=np.random.default_rng(s), bin_size=b.size)
        while True:
            p = mod.propose(b, tuple(int(d) for d in sampler.next().dims))
            if p is None:
                break
            b.place(p.size, p.position)
        utils.append(b.utilization)
    return float(np.mean(utils))


def collect_bc(cfg: GoptTrainConfig, rng: np.random.Generator):
    """Teacher states, labels and volume returns-to-go; and the skipped-state count."""
    teacher, faces = make_placement(cfg.teacher), _faces(cfg)
    data, skipped = [], 0
    for _ in range(cfg.bc_episodes):
        b = BinState(tuple(cfg.bin_size))
        sampler = ItemSampler(1, 5, rng=np.random.default_rng(rng.integers(2**31)), bin_size=b.size)
        ep = []
        while True:
            dims = tuple(int(d) for d in sampler.next().dims)
            props = [teacher.propose(b, placed_size(dims, f)) for f in faces]
            live = [(q.key, i) for i, q in enumerate(props) if q is not None]
            if not live:
                break
            fi = min(live)[1]  # jointly: the teacher's best-scored face
            p = props[fi]
            c = stack_candidates(
                [candidates(b, placed_size(dims, f), cfg.model.n_ems) for f in faces]
            )
            j = np.arange(N_SLOTS * len(faces))
            slot = (j % 2 == int(p.rotated)) & (j // N_SLOTS == fi)
            same = (c.positions == np.array(p.position)).all(axis=2) & c.feasible & slot
            hit = np.flatnonzero(same.ravel())
            vol = float(np.prod(p.size)) / b.volume
            ep.append((c, int(hit[0]) if len(hit) else -1, vol))
            b.place(p.size, p.position)
        rtg = np.cumsum([v for _, _, v in ep][::-1])[::-1]
        for (c, a, _), g in zip(ep, rtg, strict=True):
            if a < 0:
                skipped += 1
            else:
                data.append((c, a, float(g)))
    return data, skipped


def _bc(net: GoptNet, cfg: GoptTrainConfig, data, gen: torch.Generator) -> float:
    opt = adam(net.parameters(), cfg.bc_lr)
    acts = torch.tensor([a for _, a, _ in data])
    rets = torch.tensor([g for _, _, g in data], dtype=torch.float32) * cfg.reward_scale

    def loss(idx):
        logits, v = net(*batch([data[i][0] for i in idx.tolist()]))
        ce = torch.nn.functional.cross_entropy(logits, acts[idx])
        vl = ((v - rets[idx]) ** 2).mean()
        return ce + cfg.value_coef * vl, {"ce": float(ce.detach())}

    stats = minibatch_epochs(
        net, opt, len(data), cfg.bc_epochs, cfg.minibatch, _randperm(gen), loss, 1.0
    )
    return stats[-1]["ce"] if stats else 0.0


def _randperm(gen: torch.Generator):
    return lambda n: torch.randperm(n, generator=gen)


class _Rollout:
    """``n_envs`` placement envs stepped in lockstep; restarts finished episodes."""

    def __init__(self, cfg: GoptTrainConfig, rng: np.random.Generator) -> None:
        self.cfg, self.rng = cfg, rng
        self.envs = [
            PlacementTrainEnv(n_ems=cfg.model.n_ems, faces=_faces(cfg), bin_size=cfg.bin_size)
            for _ in range(cfg.n_envs)
        ]
        self.obs = [self._reset(e) for e in self.envs]
        self.finished: list[float] = []

    def _reset(self, env):
        while True:  # an empty bin always fits an item of dims <= 5
            c = env.reset(np.random.default_rng(self.rng.integers(2**31)))
            if c is not None:
                return c

    def collect(self, net: GoptNet, gen: torch.Generator) -> Rollout:
        cfg = self.cfg

        def act():
            with torch.inference_mode():
                logits, v = net(*batch(self.obs))
            dist = torch.distributions.Categorical(logits=logits)
            a = torch.multinomial(dist.probs, 1, generator=gen).squeeze(1)
            return a.numpy(), dist.log_prob(a).numpy(), v.numpy().astype(np.float64)

        def step(a):
            rews, dones = np.zeros(cfg.n_envs), np.zeros(cfg.n_envs)
            for j, env in enumerate(self.envs):
                r, c = env.step(int(a[j]))
                rews[j] = r * cfg.reward_scale
                if c is None:
                    dones[j] = 1.0
                    self.finished.append(env.bin.utilization)
                    c = self._reset(env)
                self.obs[j] = c
            return rews, dones

        def bootstrap():
            with torch.inference_mode():
                return net(*batch(self.obs))[1].numpy().astype(np.float64)

        return collect_rollout(
            cfg.rollout, act, lambda: list(self.obs), step, bootstrap, cfg.gamma, cfg.lam
        )


def _ppo_update(net, opt, cfg: GoptTrainConfig, roll: Rollout, gen: torch.Generator) -> dict:
    flat = [c for step in roll.observed for c in step]
    acts = torch.from_numpy(roll.flat_actions())
    logp_old = torch.from_numpy(roll.flat_logp())
    adv, ret = torch.from_numpy(roll.advantages), torch.from_numpy(roll.returns)
    adv = (adv - adv.mean()) / (adv.std() + 1e-8)
    s = ppo_settings(cfg)

    def loss(idx):
        logits, v = net(*batch([flat[i] for i in idx.tolist()]))
        dist = torch.distributions.Categorical(logits=logits)
        vl = ((v - ret[idx]) ** 2).mean()
        return ppo_objective(dist, acts[idx], logp_old[idx], adv[idx], vl, s)

    return ppo_epochs(net, opt, len(flat), s, _randperm(gen), loss)


def train(cfg: GoptTrainConfig, out: Path, resume: bool = False) -> Path:
    """Run (or resume) a training run in ``out``; returns the last checkpoint's path."""
    torch.set_num_threads(1)
    cfg.model.faces = len(_faces(cfg))
    out.mkdir(parents=True, exist_ok=True)
    ckpt, log = out / "last.pt", CsvLog(out / "log.csv", LOG_FIELDS)
    eval_seeds = [10_000 + i for i in range(cfg.eval_episodes)]
    cpu0 = time.process_time()

    def greedy() -> float:
        u = greedy_utilization(net.eval(), eval_seeds, cfg.model.n_ems, _faces(cfg), cfg.bin_size)
        net.train()
        return u

    rng, gen = np.random.default_rng(), torch.Generator()
    if resume and ckpt.exists():
        net, data = load_gopt(ckpt, faces=cfg.model.faces)
        net.train()
        st = data["state"]
        restore_rngs({"np_rng": rng, "torch_rng": gen}, st)
        update, cpu_used = st["update"], st["cpu_minutes"]
        opt = adam(net.parameters(), cfg.lr)
        opt.load_state_dict(st["optimizer"])
        log.truncate(update)
    else:
        ss = np.random.SeedSequence(cfg.seed)
        rng = np.random.default_rng(ss.spawn(1)[0])
        gen.manual_seed(int(ss.generate_state(1)[0]))
        torch.manual_seed(int(ss.generate_state(2)[1]))
        net = GoptNet(cfg.model)
        data, skipped = collect_bc(cfg, rng)
        ce = _bc(net, cfg, data, gen)
        update, cpu_used = 0, (time.process_time() - cpu0) / 60
        opt = adam(net.parameters(), cfg.lr)
        note = f"bc ce {ce:.3f}, {skipped} teacher states not among the candidates"
        log.start()
        log.append(dict(zip(LOG_FIELDS, [0, f"{cpu_used:.2f}", len(data), f"{greedy():.4f}", "", note], strict=True)))  # fmt: skip
    roll = _Rollout(cfg, rng)
    cpu_base = cpu_used - (time.process_time() - cpu0) / 60

    def cpu_minutes() -> float:
        return cpu_base + (time.process_time() - cpu0) / 60

    def save():
        state = {**rng_states({"np_rng": rng, "torch_rng": gen}), "update": update,
                 "optimizer": opt.state_dict(), "cpu_minutes": cpu_minutes()}  # fmt: skip
        save_gopt(ckpt, net, train_config=dataclasses.asdict(cfg), state=state)

    save()
    while update < cfg.ppo_updates and cpu_minutes() <= cfg.max_minutes:
        _ppo_update(net, opt, cfg, roll.collect(net, gen), gen)
        update += 1
        row = None
        if checkpoint_due(update, cfg.eval_every, cfg.ppo_updates):
            tu = np.mean(roll.finished[-50:]) if roll.finished else float("nan")
            row = dict(zip(LOG_FIELDS, [update, "", update * cfg.n_envs * cfg.rollout,
                                        f"{greedy():.4f}", f"{tu:.4f}", "ppo"], strict=True))  # fmt: skip
            row["cpu_minutes"] = f"{cpu_minutes():.2f}"
        if checkpoint_due(update, cfg.save_every) or row is not None:
            save()
        if row is not None:
            log.append(row)
    save()
    return ckpt

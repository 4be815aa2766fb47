"""STEP training loop: behaviour-cloning warm start from the lookahead teacher, then MOPPO.

What is STEP's own lives here: its env (:class:`~step_sim.rl.vec_env.VecEnv`), network,
preferences and batches. The rollout, GAE and PPO update are the shared core's
(:mod:`step_sim.rl.ppo_core`, configured through :func:`step_sim.rl.moppo.ppo_settings`),
and so are the log and checkpoint bookkeeping (:mod:`step_sim.rl.run_files`).

Deviation from the paper (documented): the paper trains MOPPO from scratch for millions
of env steps on a GPU. On 2 CPU cores we first clone a cheap lookahead teacher
(:mod:`step_sim.rl.teacher`) with DAgger-style mixing (the share of teacher-driven steps
decays by ``bc_beta_decay`` per update; labels are always the teacher's), at each
episode's sampled preference, then fine-tune with MOPPO at the paper's hyperparameters
(except lr, see the config). ``bc_updates=0`` is the paper's recipe.

Every update appends a CSV row to ``<out>/log.csv``; every ``checkpoint_every`` updates
``<out>/last.pt`` (full state, resumable) and ``<out>/policy.pt`` (weights + config only,
small, for shipping) are written atomically. A resumed run replays exactly: the env
states, preferences and every RNG are part of the checkpoint.
"""

from __future__ import annotations

import copy
import dataclasses
import time
from collections import deque
from pathlib import Path

import numpy as np
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.checkpoint import check_model_config, load_checkpoint, save_checkpoint
from step_sim.rl.features import obs_to_tensors, stack_obs
from step_sim.rl.moppo import Batch, bc_update, ppo_update
from step_sim.rl.networks import StepNet, acting_trace, masked_distribution
from step_sim.rl.ppo_core import collect_rollout
from step_sim.rl.preferences import PreferenceSampler
from step_sim.rl.run_files import (
    CsvLog,
    TensorBoard,
    checkpoint_due,
    episode_means,
    restore_rngs,
    rng_states,
)
from step_sim.rl.sgd import adam, torch_threads
from step_sim.rl.train_config import TrainConfig, check_config, config_to_dict
from step_sim.rl.vec_env import VecEnv, env_kwargs, episode_end_from
from step_sim.rl.warm_start import warm_start_weights

LOG_FIELDS = [
    "update", "phase", "env_steps", "episodes", "util_mean", "time_mean", "num_mean",
    "util_hi_w", "time_hi_w", "loss_a", "loss_b", "extra", "wall_s", "steps_per_s",
]  # fmt: skip


class Trainer:
    def __init__(
        self,
        cfg: TrainConfig,
        out_dir: str | Path,
        resume: str | Path | None = None,
        restart_episodes: bool = False,
        make_vec=None,
    ):
        """``restart_episodes``: on resume, start fresh episodes instead of restoring the
        pickled envs (needed when the packing code changed; the resumed run is then no
        longer bit-identical to an uninterrupted one). ``make_vec(env_kwargs, num_envs,
        workers)`` builds the env backend (default: forked workers,
        :class:`~step_sim.rl.vec_env.VecEnv`; ``train --ray``: Ray actors)."""
        self.restart_episodes = restart_episodes
        check_config(cfg)
        self.out = Path(out_dir)
        self.out.mkdir(parents=True, exist_ok=True)
        data = None
        if resume is not None:
            data = load_checkpoint(Path(resume))
            check_model_config(data, cfg.model, resume)
        self.cfg = cfg
        torch.set_num_threads(1)
        ss = np.random.SeedSequence(cfg.seed)
        s_env, s_pref, s_sgd, s_mix, s_torch = ss.spawn(5)
        self.env_rng = np.random.default_rng(s_env)
        self.pref = PreferenceSampler(
            np.random.default_rng(s_pref), cfg.n_preferences, cfg.fixed_preference,
            cfg.pref_focus, cfg.pref_focus_low,
        )  # fmt: skip
        self.sgd_rng = np.random.default_rng(s_sgd)
        self.mix_rng = np.random.default_rng(s_mix)
        torch.manual_seed(int(s_torch.generate_state(1)[0]))
        self.gen = torch.Generator().manual_seed(int(s_torch.generate_state(2)[1]))
        self.net = StepNet(cfg.model)
        if cfg.init_checkpoint and data is None:
            self.net.load_state_dict(warm_start_weights(Path(cfg.init_checkpoint), cfg.model))
        self.opt = adam(self.net.parameters(), cfg.lr)
        self.acting_net = None  # the trace the rollouts act through, made at the first act
        self.anchor: StepNet | None = None  # MOPPO's start, when anchor_coef > 0
        self.vec = (make_vec or VecEnv)(env_kwargs(cfg), cfg.num_envs, cfg.workers)
        try:  # the workers run from here: a failure (or Ctrl-C) below must stop them
            self.update = self.env_steps = self.episodes = 0
            self.wall = 0.0
            self.log = CsvLog(self.out / "log.csv", LOG_FIELDS)
            self.ends: deque = deque(maxlen=100)
            self.prefs = np.stack([self.pref.sample() for _ in range(cfg.num_envs)])
            self.obs = self.vec.reset(self._seeds(cfg.num_envs))
            if data is not None:
                self._restore(data, resume)
        except BaseException:
            self.vec.close()
            raise

    def _seeds(self, n: int) -> np.ndarray:
        return self.env_rng.integers(0, 2**31 - 1, size=n)

    @property
    def total_updates(self) -> int:
        return self.cfg.bc_updates + self.cfg.ppo_updates

    # --- checkpointing -------------------------------------------------------------
    def _rngs(self) -> dict:
        """The run's generators by checkpoint key (plus torch's global one, saved apart)."""
        return {
            "env": self.env_rng, "pref": self.pref.rng, "sgd": self.sgd_rng,
            "mix": self.mix_rng, "gen": self.gen,
        }  # fmt: skip

    def state(self) -> dict:
        return {
            "config": config_to_dict(self.cfg),
            "model": self.net.state_dict(),
            "optimizer": self.opt.state_dict(),
            "counters": {
                "update": self.update,
                "env_steps": self.env_steps,
                "episodes": self.episodes,
                "wall": self.wall,
            },  # fmt: skip
            "rng": {**rng_states(self._rngs()), "torch": torch.get_rng_state()},
            "envs": self.vec.get_state(),
            "prefs": torch.from_numpy(np.asarray(self.prefs, np.float32)),
            "ends": [dataclasses.asdict(e) for e in self.ends],
            "anchor": None if self.anchor is None else self.anchor.state_dict(),
        }

    def _restore(self, data: dict, path) -> None:
        try:
            self.net.load_state_dict(data["model"])
            self.opt.load_state_dict(data["optimizer"])
            c = data["counters"]
            self.update, self.env_steps = c["update"], c["env_steps"]
            self.episodes, self.wall = c["episodes"], c["wall"]
            restore_rngs(self._rngs(), data["rng"])
            torch.set_rng_state(data["rng"]["torch"])
            if self.restart_episodes:
                self.obs = self.vec.reset(self._seeds(self.cfg.num_envs))
            else:
                self.obs = self.vec.set_state(data["envs"])
                self.prefs = torch.as_tensor(data["prefs"]).numpy().astype(np.float32)
            self.ends = deque((episode_end_from(e) for e in data["ends"]), maxlen=100)
            if data.get("anchor") is not None:
                self.anchor = StepNet(self.cfg.model).requires_grad_(False)
                self.anchor.load_state_dict(data["anchor"])
        except (KeyError, ValueError, RuntimeError, TypeError, AttributeError) as exc:
            raise CheckpointError(
                f"checkpoint {str(path)!r} does not match this run: {exc!r}"
            ) from exc
        self.log.truncate(self.update)

    def save(self) -> None:
        state = self.state()
        save_checkpoint(self.out / "last.pt", state)
        self.save_policy("policy.pt", state)

    def save_policy(self, name: str, state: dict | None = None) -> None:
        """The small shippable checkpoint (weights + config + counters) as ``<out>/name``."""
        state = state if state is not None else self.state()
        save_checkpoint(self.out / name, {k: state[k] for k in ("config", "model", "counters")})

    # --- collection ------------------------------------------------------------------
    def _step(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        obs, rewards, dones, ends = self.vec.step(actions, self._seeds(self.cfg.num_envs))
        self.env_steps += self.cfg.num_envs
        for e in ends:
            e.preference = tuple(float(x) for x in self.prefs[e.env_index])
            self.ends.append(e)
            self.episodes += 1
            self.prefs[e.env_index] = self.pref.sample()
        self.obs = obs
        return rewards, dones

    def _policy(self, obs: list[dict], prefs: np.ndarray):
        batch = obs_to_tensors(stack_obs(obs), prefs)
        if self.acting_net is None:
            self.acting_net = acting_trace(self.net, batch)
        with torch.no_grad():
            logits, values = self.acting_net(batch)
        dist = masked_distribution(logits)
        actions = torch.multinomial(dist.probs, 1, generator=self.gen).squeeze(1)
        return actions.numpy(), dist.log_prob(actions).numpy(), values.numpy()

    def _bc_batch(self) -> Batch:
        beta = self.cfg.bc_beta_decay**self.update
        obs_l, prefs_l, act_l, tgt_l = [], [], [], []
        for _ in range(self.cfg.bc_steps):
            c = self.cfg
            best = self.vec.teacher(
                self.prefs, c.teacher_horizon, c.teacher_waste_weight, c.teacher_see_next,
                c.teacher_contact_weight, c.teacher_key_unit,
            )  # fmt: skip
            teacher = best.argmax(1)
            student, _, _ = self._policy(self.obs, self.prefs)
            use_teacher = self.mix_rng.random(self.cfg.num_envs) < beta
            obs_l += self.obs
            prefs_l.append(self.prefs.copy())
            act_l.append(teacher)
            tgt_l.append(best)
            self._step(np.where(use_teacher, teacher, student))
        return Batch(
            stack_obs(obs_l), np.concatenate(prefs_l), np.concatenate(act_l),
            targets=np.concatenate(tgt_l),
        )  # fmt: skip

    def _ppo_batch(self) -> Batch:
        c = self.cfg
        roll = collect_rollout(
            c.rollout_steps,
            act=lambda: self._policy(self.obs, self.prefs),
            observe=lambda: (self.obs, self.prefs.copy()),
            step=self._step,
            bootstrap=lambda: self._policy(self.obs, self.prefs)[2],
            gamma=c.gamma,
            lam=c.gae_lambda,
        )
        return Batch(
            stack_obs([o for obs, _ in roll.observed for o in obs]),
            np.concatenate([prefs for _, prefs in roll.observed]),
            roll.flat_actions(), roll.flat_logp(), roll.advantages, roll.returns,
        )  # fmt: skip

    # --- main loop -----------------------------------------------------------------------
    def train_one(self) -> dict:
        t0 = time.perf_counter()
        steps0 = self.env_steps
        if self.update < self.cfg.bc_updates:
            phase = "bc"
            for g in self.opt.param_groups:
                g["lr"] = self.cfg.bc_lr
            with torch_threads(self.cfg.rollout_threads):
                batch = self._bc_batch()
            with torch_threads(self.cfg.sgd_threads):
                s = bc_update(self.net, self.opt, batch, self.cfg, self.sgd_rng)
            la, lb, extra = s["bc_loss"], s["bc_acc"], 0.0
        else:
            phase = "ppo"
            for g in self.opt.param_groups:
                g["lr"] = self.cfg.lr
            c, ppo_update_index = self.cfg, self.update - self.cfg.bc_updates
            warm = ppo_update_index < c.critic_warmup
            if c.anchor_coef > 0 and self.anchor is None:
                self.anchor = copy.deepcopy(self.net).requires_grad_(False)
            coef = c.anchor_coef * c.anchor_decay ** max(0, ppo_update_index - c.critic_warmup)
            with torch_threads(c.rollout_threads):
                batch = self._ppo_batch()
            with torch_threads(c.sgd_threads):
                s = ppo_update(
                    self.net, self.opt, batch, c, self.sgd_rng, not warm, self.anchor, coef
                )
            la, lb, extra = s["policy_loss"], s["value_loss"], s["entropy"]
        dt = time.perf_counter() - t0
        self.wall += dt
        self.update += 1
        return {
            "update": self.update, "phase": phase, "env_steps": self.env_steps,
            "episodes": self.episodes, **episode_means(list(self.ends)),
            "loss_a": la, "loss_b": lb, "extra": extra, "wall_s": round(self.wall, 2),
            "steps_per_s": (self.env_steps - steps0) / max(dt, 1e-9),
        }  # fmt: skip

    def run(self, progress: bool = True, stop_after: int | None = None) -> list[dict]:
        """Train to ``total_updates`` (or ``stop_after`` more updates); returns the log rows."""
        from tqdm import tqdm

        rows = []
        end = (
            self.total_updates
            if stop_after is None
            else min(self.total_updates, self.update + stop_after)
        )
        bar = tqdm(total=end, initial=self.update, disable=not progress, desc="train")
        tb = TensorBoard(self.out / "tb")
        self.log.ensure()
        while self.update < end:
            row = self.train_one()
            rows.append(row)
            if self.update % self.cfg.log_every == 0:
                self.log.append(row)
                tb.add_row(row, self.update)
            if checkpoint_due(self.update, self.cfg.checkpoint_every, end):
                self.save()
            if self.cfg.keep_every and self.update % self.cfg.keep_every == 0:
                self.save_policy(f"policy_{self.update:05d}.pt")
            if self.update == self.cfg.bc_updates:  # keep the warm start for the ablation
                self.save_policy("bc_policy.pt")
            bar.update(1)
            bar.set_postfix(phase=row["phase"], util=f"{row['util_mean']:.3f}")
        bar.close()
        tb.close()
        return rows

    def close(self) -> None:
        self.vec.close()

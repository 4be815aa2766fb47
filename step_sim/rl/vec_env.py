"""Packing envs stepped in worker processes (both cores), with auto-reset.

The training process keeps the network; workers hold ``num_envs / workers`` envs each
and only run numpy (the env and the lookahead teacher). ``workers=0`` steps the envs
in-process (tests, debugging). Episode seeds come from the caller, so a run is
reproducible and resumable: :meth:`get_state` is each env's episode seed and the actions
taken since (plain integers, no pickle: a checkpoint holds no code), and
:meth:`set_state` rebuilds the envs by replaying them (the env is deterministic given its
seed and actions).

Workers die with their parent: on Linux the kernel sends them SIGKILL when the training
process exits for any reason (``kill -9`` included, :func:`step_sim.workers.die_with_parent`),
and they ignore Ctrl-C, which the parent handles by closing them.
"""

from __future__ import annotations

import multiprocessing as mp
import os
from dataclasses import dataclass

import numpy as np

from step_sim.bins import PAPER_BIN, grid_bin
from step_sim.rl.teacher import WASTE_WEIGHT


@dataclass
class EpisodeEnd:
    """Summary of a finished episode."""

    env_index: int
    utilization: float
    total_time: float
    num: int
    preference: tuple[float, float] | None = None


class _EnvGroup:
    """A list of envs with auto-reset; lives in a worker (or in-process)."""

    def __init__(self, env_kwargs: dict, n: int):
        from step_sim.packing.env import PackingEnv

        self.envs = [PackingEnv(**env_kwargs) for _ in range(n)]
        self.obs: list[dict] = [None] * n
        self.time = [0.0] * n
        self.num = [0] * n
        self.seeds = [0] * n
        self.actions: list[list[int]] = [[] for _ in range(n)]

    def _reset_one(self, i: int, seed: int) -> None:
        self.obs[i], _ = self.envs[i].reset(seed=int(seed))
        self.time[i], self.num[i] = 0.0, 0
        self.seeds[i], self.actions[i] = int(seed), []

    def reset(self, seeds):
        for i, seed in enumerate(seeds):
            self._reset_one(i, seed)
        return list(self.obs)

    def step(self, actions, reset_seeds):
        rewards, dones, ends = [], [], []
        for i, (a, seed) in enumerate(zip(actions, reset_seeds, strict=True)):
            obs, r, term, trunc, info = self.envs[i].step(int(a))
            self.actions[i].append(int(a))
            self.time[i] += float(info["time_cost"])
            self.num[i] += 1
            rewards.append(np.asarray(r, np.float32))
            done = bool(term or trunc or obs["action_mask"].sum() == 0)
            dones.append(done)
            if done:
                ends.append((i, float(info["utilization"]), self.time[i], self.num[i]))
                self._reset_one(i, seed)
            else:
                self.obs[i] = obs
        return list(self.obs), np.stack(rewards), np.asarray(dones), ends

    def teacher(self, prefs, horizon, waste_weight, see_next=True, contact_weight=0.0,
                key_unit=0.0):  # fmt: skip
        from step_sim.rl.teacher import teacher_targets

        return [
            teacher_targets(
                env,
                obs,
                w,
                horizon=horizon,
                waste_weight=waste_weight,
                see_next=see_next,
                contact_weight=contact_weight,
                key_unit=key_unit,
            )  # fmt: skip
            for env, obs, w in zip(self.envs, self.obs, prefs, strict=True)
        ]

    def get_state(self) -> dict:
        """Plain data: per env its episode seed, the actions since, and the episode's
        running time and step count."""
        return {
            "seeds": list(self.seeds),
            "actions": [list(a) for a in self.actions],
            "time": list(self.time),
            "num": list(self.num),
        }

    def set_state(self, state: dict) -> list[dict]:
        """Rebuild the envs from :meth:`get_state` by replay; returns the observations."""
        seeds, actions = state["seeds"], state["actions"]
        if len(seeds) != len(self.envs) or len(actions) != len(self.envs):
            raise ValueError(f"state holds {len(seeds)} envs, this group {len(self.envs)}")
        for i, (seed, acts) in enumerate(zip(seeds, actions, strict=True)):
            self._reset_one(i, int(seed))
            for a in acts:
                self.obs[i], *_ = self.envs[i].step(int(a))
            self.actions[i] = [int(a) for a in acts]
        self.time = [float(t) for t in state["time"]]
        self.num = [int(n) for n in state["num"]]
        return list(self.obs)


def _worker(conn, env_kwargs, n, parent_pid, inherited=()):
    import torch

    from step_sim.workers import die_with_parent

    die_with_parent(parent_pid)
    for c in inherited:  # the parent's ends of earlier workers' pipes, copied by fork
        c.close()
    torch.set_num_threads(1)
    group = _EnvGroup(env_kwargs, n)
    while True:
        try:
            cmd, payload = conn.recv()
        except (EOFError, OSError):  # parent gone: exit instead of lingering
            return
        if cmd == "close":
            conn.close()
            return
        try:
            conn.send(("ok", getattr(group, cmd)(*payload)))
        except Exception as exc:  # report to the parent instead of dying silently
            conn.send(("error", repr(exc)))


class VecEnv:
    """``num_envs`` envs in ``workers`` processes (0 = in-process)."""

    def __init__(self, env_kwargs: dict, num_envs: int, workers: int = 2):
        self.num_envs = num_envs
        self.workers = max(0, min(workers, num_envs))
        if self.workers == 0:
            self.groups = [_EnvGroup(env_kwargs, num_envs)]
            self.slices = [slice(0, num_envs)]
            self.conns = []
            return
        bounds = np.linspace(0, num_envs, self.workers + 1).astype(int)
        self.slices = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        ctx = mp.get_context("fork")
        self.conns, self.procs = [], []
        for s in self.slices:
            parent, child = ctx.Pipe()
            p = ctx.Process(
                target=_worker,
                args=(child, env_kwargs, s.stop - s.start, os.getpid(), (*self.conns, parent)),
                daemon=True,
            )
            p.start()
            child.close()  # the worker holds it; the parent's copy would keep it open
            self.conns.append(parent)
            self.procs.append(p)

    def _call(self, cmd, *per_group_args):
        if not self.conns:
            return [getattr(self.groups[0], cmd)(*per_group_args)]
        payloads = [
            tuple(a[s] if a is not None else None for a in per_group_args) for s in self.slices
        ]
        return self._call_each(cmd, payloads)

    def _call_each(self, cmd, payloads):
        if not self.conns:
            return [getattr(self.groups[0], cmd)(*payloads[0])]
        for conn, p in zip(self.conns, payloads, strict=True):
            conn.send((cmd, p))
        out = []
        for conn in self.conns:
            status, value = conn.recv()
            if status != "ok":
                raise RuntimeError(f"env worker failed in {cmd}: {value}")
            out.append(value)
        return out

    def reset(self, seeds: np.ndarray) -> list[dict]:
        return [o for part in self._call("reset", np.asarray(seeds)) for o in part]

    def step(self, actions: np.ndarray, reset_seeds: np.ndarray):
        """Returns (obs list, rewards (n, 2), dones (n,), list[EpisodeEnd])."""
        parts = self._call("step", np.asarray(actions), np.asarray(reset_seeds))
        obs, rewards, dones, ends = [], [], [], []
        for s, (o, r, d, e) in zip(self.slices, parts, strict=True):
            obs += o
            rewards.append(r)
            dones.append(d)
            ends += [
                EpisodeEnd(int(s.start + i), u, t, n) for i, u, t, n in e
            ]  # plain ints: checkpoints hold no numpy scalars
        return obs, np.concatenate(rewards), np.concatenate(dones), ends

    def teacher(
        self,
        prefs: np.ndarray,
        horizon: int = 1,
        waste_weight: float = WASTE_WEIGHT,
        see_next: bool = True,
        contact_weight: float = 0.0,
        key_unit: float = 0.0,
    ) -> np.ndarray:
        args = (horizon, waste_weight, see_next, contact_weight, key_unit)
        parts = self._call_each(
            "teacher",
            [(prefs[s], *args) for s in self.slices] if self.conns else [(prefs, *args)],
        )
        return np.asarray([a for part in parts for a in part], np.int64)

    def get_state(self) -> list[dict]:
        """One plain-data state per worker group (see :meth:`_EnvGroup.get_state`)."""
        return self._call_each("get_state", [()] * max(1, len(self.conns)))

    def set_state(self, states: list[dict]) -> list[dict]:
        """Restore :meth:`get_state`'s states by replay; returns all observations."""
        if len(states) != max(1, len(self.conns)):
            raise ValueError(
                f"state has {len(states)} worker groups, this VecEnv {len(self.conns)}"
            )
        return [o for part in self._call_each("set_state", [(s,) for s in states]) for o in part]

    def close(self) -> None:
        for conn in self.conns:
            try:
                conn.send(("close", ()))
            except (BrokenPipeError, OSError):
                pass
        for p in getattr(self, "procs", []):
            p.join(timeout=5)
        self.conns = []


def env_kwargs(cfg) -> dict:
    """The PackingEnv keyword arguments of a training config (a ``TrainConfig``)."""
    grid = grid_bin(getattr(cfg, "bin", PAPER_BIN))
    return {
        "bin_size": grid.size,
        "keep_out": grid.keep_out,
        "buffer_size": cfg.buffer_size,
        "n_ems": cfg.n_ems,
        "cost_model": cfg.cost_model,
        "faces": tuple(cfg.faces),
        "placement": cfg.placement,
        "face_features": cfg.model.face_features > 0,
        "end_rule": getattr(cfg, "end_rule", "none-fits"),
    }


def episode_end_from(data: dict) -> EpisodeEnd:
    """An :class:`EpisodeEnd` from its checkpointed dict (the preference back to a tuple)."""
    end = EpisodeEnd(**data)
    if end.preference is not None:
        end.preference = tuple(end.preference)
    return end

"""Batched greedy evaluation of a STEP network: many episodes stepped in lockstep so one
forward pass serves up to ``batch_envs`` decisions (the sweep over preferences would be
~10x slower at batch 1)."""

from __future__ import annotations

import numpy as np
import torch

from step_sim.rl.features import obs_to_tensors, stack_obs
from step_sim.seeds import episode_seeds


@torch.no_grad()
def evaluate_network(
    net,
    env_kwargs: dict,
    preferences: np.ndarray,
    episodes: int,
    seed: int = 0,
    batch_envs: int = 64,
    policy_name: str = "step",
) -> list[list[dict]]:
    """Greedy episodes of ``net`` for each preference; returns records[pref][episode]."""
    from step_sim.packing.env import PackingEnv

    # small matrices: a second intra-op thread only spins, and on a loaded 2-core machine it
    # made this loop 15x slower (16 episodes at k = 1: 30 s with 2 threads, 1.8 s with 1)
    torch.set_num_threads(1)
    preferences = np.asarray(preferences, np.float32).reshape(-1, 2)
    if getattr(getattr(net, "cfg", None), "face_features", 0):
        env_kwargs = {**env_kwargs, "face_features": True}
    # the item streams of `step-sim evaluate`, shared by every preference: common random
    # numbers make the sweep's points comparable
    seeds = [s.env for s in episode_seeds(seed, episodes)]
    jobs = [(p, e) for p in range(len(preferences)) for e in range(episodes)]
    records: list[list[dict]] = [[None] * episodes for _ in preferences]
    envs = [PackingEnv(**env_kwargs) for _ in range(min(batch_envs, len(jobs)))]
    active: list[tuple[int, int, dict] | None] = [None] * len(envs)
    next_job = 0

    def start(slot: int) -> None:
        nonlocal next_job
        if next_job >= len(jobs):
            active[slot] = None
            return
        p, e = jobs[next_job]
        next_job += 1
        obs, _ = envs[slot].reset(seed=seeds[e])
        active[slot] = (p, e, obs)
        if obs["action_mask"].sum() == 0:  # nothing fits at all: an empty episode
            finish(slot)

    def finish(slot: int) -> None:
        p, e, _ = active[slot]
        records[p][e] = envs[slot].record(policy_name, preferences[p].tolist())
        start(slot)

    for slot in range(len(envs)):
        start(slot)
    while any(a is not None for a in active):
        slots = [i for i, a in enumerate(active) if a is not None]
        obs = stack_obs([active[i][2] for i in slots])
        prefs = np.stack([preferences[active[i][0]] for i in slots])
        # eager on purpose: the batch shrinks as episodes end, and a traced graph re-profiles
        # and re-optimizes for every new shape (measured ~10x slower here)
        logits, _ = net(obs_to_tensors(obs, prefs))
        actions = logits.argmax(-1).numpy()
        for i, a in zip(slots, actions, strict=True):
            p, e, _ = active[i]
            obs_i, _, term, trunc, _ = envs[i].step(int(a))
            active[i] = (p, e, obs_i)
            if term or trunc or obs_i["action_mask"].sum() == 0:
                finish(i)
    return records

"""Generalized advantage estimation, one implementation for every learner: per objective
for the vector rewards of MOPPO (``(T, n_envs, d)``) and for the scalar rewards of the
placement learner (``(T, n_envs)``)."""

from __future__ import annotations

import numpy as np


def vector_gae(
    rewards: np.ndarray,
    values: np.ndarray,
    dones: np.ndarray,
    last_values: np.ndarray,
    gamma: float = 1.0,
    lam: float = 0.97,
) -> tuple[np.ndarray, np.ndarray]:
    """GAE computed independently for each objective.

    rewards, values: (T, n_envs, d) or (T, n_envs) for one objective; dones: (T, n_envs)
    -- 1 where step t ended the episode (so nothing is bootstrapped across it);
    last_values: (n_envs, d) or (n_envs,), the critic at the state after the last step.
    Returns (advantages, returns) shaped like ``rewards``, float32, with returns =
    advantages + values (the critic's regression target), both computed in float64.
    """
    T = rewards.shape[0]
    adv = np.zeros_like(rewards, dtype=np.float64)
    running = np.zeros_like(last_values, dtype=np.float64)
    next_values = last_values.astype(np.float64)
    extra = (None,) * (rewards.ndim - 2)  # broadcast the (n_envs,) mask over objectives
    for t in reversed(range(T)):
        alive = (1.0 - dones[t].astype(np.float64))[(slice(None), *extra)]
        delta = rewards[t] + gamma * next_values * alive - values[t]
        running = delta + gamma * lam * alive * running
        adv[t] = running
        next_values = values[t]
    return adv.astype(np.float32), (adv + values).astype(np.float32)

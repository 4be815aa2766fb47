"""Per-objective generalized advantage estimation (vector rewards, vector values)."""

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

    rewards, values: (T, n_envs, d); dones: (T, n_envs) -- 1 where step t ended the
    episode (so nothing is bootstrapped across it); last_values: (n_envs, d), the critic
    at the state after the last step. Returns (advantages, returns), both (T, n_envs, d),
    with returns = advantages + values (the critic's regression target).
    """
    T = rewards.shape[0]
    adv = np.zeros_like(rewards, dtype=np.float64)
    running = np.zeros_like(last_values, dtype=np.float64)
    next_values = last_values.astype(np.float64)
    for t in reversed(range(T)):
        alive = (1.0 - dones[t].astype(np.float64))[:, None]
        delta = rewards[t] + gamma * next_values * alive - values[t]
        running = delta + gamma * lam * alive * running
        adv[t] = running
        next_values = values[t]
    return adv.astype(np.float32), (adv + values).astype(np.float32)

"""Shared checks for the rl tests."""

from __future__ import annotations

import numpy as np


def play_valid_episode(env, policy, seed: int, w=(0.95, 0.05), max_steps: int = 300) -> dict:
    """Play one episode to its end, asserting every action is feasible; its record."""
    w = np.asarray(w, dtype=float)
    obs, _ = env.reset(seed=seed)
    term = trunc = False
    for _ in range(max_steps):
        a = policy.act(env, obs, w)
        assert obs["action_mask"][a] == 1
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break
    assert term or trunc, "the episode did not end"
    return env.record(getattr(policy, "name", "policy"), w)

"""Synthetic observations matching the packing env's observation contract."""

from __future__ import annotations

import numpy as np
import pytest


def synthetic_obs(rng: np.random.Generator, k: int = 3, n_ems: int = 8) -> dict:
    n_real = int(rng.integers(1, n_ems + 1))
    lo = rng.integers(0, 6, size=(n_ems, 3))
    ems = np.concatenate([lo, lo + rng.integers(1, 5, size=(n_ems, 3))], 1).astype(np.float32)
    ems[n_real:] = 0
    n_items = int(rng.integers(1, k + 1))
    faces = np.concatenate(
        [
            rng.integers(1, 6, (5 * k, 3)),
            rng.integers(0, 8, (5 * k, 3)),
            rng.integers(0, 2, (5 * k, 1)),
        ],
        1,
    ).astype(np.float32)
    item_mask = np.zeros(5 * k, np.int8)
    item_mask[: 5 * n_items] = 1
    action_mask = (rng.random(5 * k) < 0.6).astype(np.int8) * item_mask
    action_mask[0] = 1
    return {
        "ems": ems,
        "ems_mask": (np.arange(n_ems) < n_real).astype(np.int8),
        "item_faces": faces * item_mask[:, None],
        "time_costs": (rng.integers(0, 8, (5 * k, 1)) * item_mask[:, None]).astype(np.float32),
        "action_mask": action_mask,
        "item_mask": item_mask,
    }


@pytest.fixture
def obs_batch():
    from step_sim.rl.features import stack_obs

    rng = np.random.default_rng(0)
    obs = [synthetic_obs(rng) for _ in range(6)]
    prefs = np.stack([[w, 1 - w] for w in rng.random(6)]).astype(np.float32)
    return stack_obs(obs), prefs

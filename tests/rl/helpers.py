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


def assert_resume_replays(cfg, finished, folder, stop_after: int) -> None:
    """A run of ``cfg`` stopped after ``stop_after`` updates (its checkpoint) and resumed in
    ``folder`` ends with exactly the weights of ``finished``, the uninterrupted run's
    Trainer."""
    import torch

    from step_sim.rl.train import Trainer

    b = Trainer(cfg, folder)
    b.run(progress=False, stop_after=stop_after)
    b.close()
    c = Trainer(cfg, folder, resume=folder)
    c.run(progress=False)
    c.close()
    for k, v in finished.net.state_dict().items():
        assert torch.equal(v, c.net.state_dict()[k]), k

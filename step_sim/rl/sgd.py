"""The minibatch loop both learners train with (STEP's MOPPO and behaviour cloning in
:mod:`step_sim.rl.moppo`, the placement network's in :mod:`step_sim.rl.gopt_train`):
epochs of one shuffled pass over the samples, a loss per minibatch, the gradient clipped
to a norm, an optimizer step. The caller's ``permute`` draws the order (each learner keeps
its own generator, so a resumed run replays exactly) and its ``loss`` reads the samples.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Sequence

import torch


def minibatch_epochs(
    net: torch.nn.Module,
    optimizer: torch.optim.Optimizer,
    n: int,
    epochs: int,
    batch_size: int,
    permute: Callable[[int], Sequence],
    loss: Callable[[Sequence], tuple[torch.Tensor, dict]],
    max_grad_norm: float,
) -> list[dict]:
    """``epochs`` passes over ``n`` samples in minibatches of ``batch_size`` (the last one
    of a pass may be smaller); ``permute(n)`` gives each pass's order (a numpy array or a
    torch tensor), ``loss(idx)`` the minibatch's loss and its stats. Returns the stats of
    every minibatch, in order."""
    stats = []
    for _ in range(epochs):
        order = permute(n)
        for start in range(0, n, batch_size):
            value, s = loss(order[start : start + batch_size])
            optimizer.zero_grad()
            value.backward()
            torch.nn.utils.clip_grad_norm_(net.parameters(), max_grad_norm)
            optimizer.step()
            stats.append(s)
    return stats


@contextlib.contextmanager
def sgd_threads(n: int):
    """Torch's intra-op threads at ``n`` inside the block (the update), 1 after it (the
    rollout's small per-step batches, where a second thread only spins)."""
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(1)

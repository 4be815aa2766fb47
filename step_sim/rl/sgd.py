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


def adam(params, lr: float) -> torch.optim.Adam:
    """The learners' optimizer: Adam with its fused CPU kernel (one update of all 126
    tensors of step-cpu's network takes about 1 ms instead of 5 with the per-tensor loop)."""
    return torch.optim.Adam(params, lr=lr, fused=True)


@contextlib.contextmanager
def torch_threads(n: int):
    """Torch's intra-op threads at ``n`` inside the block (an update, or a collection whose
    env workers idle while the policy runs), 1 after it (what the rest of the training
    process, e.g. in-process envs and the teacher, assumes)."""
    torch.set_num_threads(n)
    try:
        yield
    finally:
        torch.set_num_threads(1)

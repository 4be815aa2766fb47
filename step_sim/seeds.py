"""The seeds of a run's episodes: one derivation for every entry point.

Episode ``i`` of a run with root seed ``seed`` draws from the child
``SeedSequence(seed, spawn_key=(i,))``, which equals ``SeedSequence(seed).spawn(n)[i]``
for any n: its children 0, 1, 2 seed the item stream, the policy and the physics cell
(docs/design.md, "Randomness"). The grid commands, the batched network evaluation, the
experiments and the physics specs (``EpisodeSpec.seeds``) all read :func:`episode_seeds`,
so episode 3 of a 20-episode run is episode 3 of a 5-episode run, in one process or in a
pool. Pure numpy.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class EpisodeSeeds(NamedTuple):
    """The seeds of one episode of a run."""

    env: int
    """The item stream's seed (``env.reset(seed=...)``)."""
    rng: np.random.Generator
    """The policy's generator (``policy.reset(rng)``)."""
    physics: int
    """The physics cell's seed (``sim.load(task, seed)``)."""


def episode_seeds(seed: int, episodes: int = 1, start: int = 0) -> list[EpisodeSeeds]:
    """The seeds of episodes ``start`` .. ``start + episodes - 1`` of the run with root
    ``seed``: episode ``i`` from the child ``SeedSequence(seed).spawn(n)[i]`` (any n)."""
    out = []
    for index in range(start, start + episodes):
        child = np.random.SeedSequence(seed, spawn_key=(index,))
        env_c, pol_c, phys_c = child.spawn(3)
        out.append(
            EpisodeSeeds(
                int(env_c.generate_state(1)[0] >> 1),
                np.random.default_rng(pol_c),
                int(phys_c.generate_state(1)[0] >> 1),
            )
        )
    return out

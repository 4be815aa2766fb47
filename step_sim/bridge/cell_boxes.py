"""Which boxes the physics cell is built with: the join hands the cell its box list.

MuJoCo cannot add bodies at run time, so the cell's model holds a fixed list of boxes,
drawn up front from the episode's own seeded item stream: the k items in the buffer at
reset and the next :data:`CELL_ITEMS` (or the spec's ``max_items``). No open-loop grid
episode is played to size the cell. An episode that would need more boxes than the cell
holds stops there and says so in the record (``sim.stopped``, a non-null string), and
``evaluate --sim`` counts such episodes in its row: it never runs out silently.
"""

from __future__ import annotations

import numpy as np

CELL_ITEMS = 64
"""Actions a physics episode may take (boxes built beyond the first k). Grid episodes of
``reorient-space``, ``top-face-space`` and ``step`` at k = 3 on the heuristic-tool /
contact-tool placements take at most 50 items (seeds 0-19, measured when this was set);
closed loop, withdrawn boxes free grid space and an episode may take more (the longest in
experiments/results/physics_episodes.md took 52 actions). More boxes cost model build and
stepping time (sleeping boxes still collide-check against the parking area)."""


def box_specs(items, cell_m: float = 0.08) -> list:
    """``sim.BoxSpec`` per packing-core item (id, dims, surfaces), in stream order."""
    from step_sim.sim.boxes import BoxSpec

    return [BoxSpec.from_item(it, cell_m) for it in items]


def episode_items(env, n: int) -> list:
    """The buffer of a freshly reset env plus the next ``n`` items of its stream (the env's
    own stream is not advanced: a copy is drawn from)."""
    stream = env.sampler.copy()
    return list(env.buffer) + [stream.next() for _ in range(n)]


def stream_specs(seed: int, n: int, low: int = 1, high: int = 5) -> list:
    """``n`` box specs from a seeded packing-core item stream (for cells shown without an
    episode, e.g. ``step-sim render``)."""
    from step_sim.packing import ItemSampler

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    sampler = ItemSampler(low=low, high=high, rng=rng)
    return box_specs([sampler.next() for _ in range(n)])

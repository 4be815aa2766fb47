"""Stable pre-filled bin contents for tests and the benchmark (no packing core needed).

Three full layers of equal-height boxes over the same 9 x 12-cell footprint, so every box
is fully supported: layer 0 nine 3x4x2 boxes, layer 1 twelve 3x3x2, layer 2 nine 3x4x3
(30 boxes, 0.48 m high). Surface categories are drawn from the seed.
"""

from __future__ import annotations

import numpy as np

from step_sim.sim.boxes import FACES, BoxSpec

LAYERS = (((3, 4, 2), 3, 3), ((3, 3, 2), 3, 4), ((3, 4, 3), 3, 3))
"""(dims, count along x, count along y) per layer."""


def layered_stack(
    seed: int = 0, first_id: int = 1000, cell_m: float = 0.08, n: int = 30
) -> list[tuple[BoxSpec, tuple[int, int, int]]]:
    """Up to n (BoxSpec, grid position) pairs, bottom layer first."""
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    out, z = [], 0
    for dims, nx, ny in LAYERS:
        for iy in range(ny):
            for ix in range(nx):
                if len(out) == n:
                    return out
                surfaces = {f: int(rng.integers(0, 3)) for f in FACES}
                spec = BoxSpec(first_id + len(out), dims, surfaces, cell_m)
                out.append((spec, (ix * dims[0], iy * dims[1], z)))
        z += dims[2]
    return out

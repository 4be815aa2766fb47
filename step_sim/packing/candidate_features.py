"""Per item-face features of each proposed placement, read off the height map.

The STEP network sees EMS boxes and each item-face's size and proposed position, but not
the height map, so it cannot tell how many empty cells a placement traps under the item or
how much of its sides it rests against: the two terms the lookahead teacher scores first
(:mod:`step_sim.rl.teacher`). With ``EnvConfig.face_features`` the env adds them as the
observation ``face_features`` (5k, 2), zero where the item-face is masked:

    hollow        empty cells under the item's footprint (z - height map, summed)
    side_contact  cell faces of its four sides touching a wall or a neighbour column
"""

from __future__ import annotations

import numpy as np

from step_sim.packing.placement import side_contact

FEATURES = ("hollow", "side_contact")


def candidate_features(heightmap: np.ndarray, rows: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(n, 2) float32 features of proposal ``rows`` (sx, sy, sz, x, y, z, rotated) where
    ``mask`` is set; repeated proposals (same size and position) are computed once."""
    out = np.zeros((len(rows), len(FEATURES)), np.float32)
    seen: dict[tuple, tuple[int, int]] = {}
    for a in np.flatnonzero(mask):
        key = tuple(int(v) for v in rows[a, :6])
        feats = seen.get(key)
        if feats is None:
            sx, sy, sz, x, y, z = key
            hollow = int((z - heightmap[x : x + sx, y : y + sy]).sum())
            feats = seen[key] = (hollow, side_contact(heightmap, (sx, sy, sz), (x, y, z)))
        out[a] = feats
    return out

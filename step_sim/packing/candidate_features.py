"""Per item-face features of each proposed placement, read off the height map.

The STEP network sees EMS boxes and each item-face's size and proposed position, but not
the height map, so it cannot tell how many empty cells a placement traps under the item or
how much of its sides it rests against: the two terms the lookahead teacher scores first
(:mod:`step_sim.rl.teacher`). With ``EnvConfig.face_features`` the env adds them as the
observation ``face_features`` (5k, 3), zero where the item-face is masked:

    hollow        empty cells under the item's footprint (z - height map, summed)
    side_contact  cell faces of its four sides touching a wall or a neighbour column
    key_margin    how much worse the placement module's score of this face is than the
                  item's best face (:func:`key_margins`; 0 unless the module's key is a
                  score, the CEM-tuned linear ones)

A network reads the first ``ModelConfig.face_features`` of them (the shipped ones 2).
"""

from __future__ import annotations

import numpy as np

from step_sim.packing.placement import side_contact

FEATURES = ("hollow", "side_contact")
"""What :func:`candidate_features` computes; the observation appends ``key_margin``."""
OBS_FEATURES = (*FEATURES, "key_margin")
"""The columns of the ``face_features`` observation."""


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


def key_margins(keys: np.ndarray, mask: np.ndarray, n_faces: int, key_scale: float) -> np.ndarray:
    """(n, 1) float32: per item-face, its proposal key minus the lowest key among the valid
    faces of the same item (slots of ``n_faces`` actions), over ``key_scale``; 0 where
    masked. The key is lower-is-better, so the item's best face has margin 0."""
    out = np.zeros((len(keys), 1), np.float32)
    for start in range(0, len(keys), n_faces):
        valid = np.flatnonzero(mask[start : start + n_faces]) + start
        if valid.size:
            k = keys[valid].astype(np.float64)
            out[valid, 0] = (k - k.min()) / key_scale
    return out


def observed_features(heightmap, rows, mask, keys, n_faces: int, key_is_score: bool) -> np.ndarray:
    """The ``face_features`` observation (n, 3): :func:`candidate_features` and the key
    margin (zero columns when the placement's key is not a score)."""
    from step_sim.packing._linear_kernel import KEY_SCALE

    margins = (
        key_margins(keys, mask, n_faces, KEY_SCALE)
        if key_is_score
        else np.zeros((len(rows), 1), np.float32)
    )
    return np.concatenate([candidate_features(heightmap, rows, mask), margins], axis=1)

"""Reference heuristic policies over :class:`~step_sim.packing.env.PackingEnv` (any buffer k).

* ``random``: uniform over the valid item-faces.
* ``top-face-space``: top faces only (both in-plane rotations, chosen by the placement
  module), best space score.
* ``reorient-space``: the three principal faces top / front / left (back and right give
  the same placed sizes as front and left, and the paper's ReorientSpace never picks
  them), best space score.
* ``reorient-time``: least time cost over all five faces; space score breaks ties.

Space score (lower is better), over the placement the module proposes:
``(placement score, -footprint area, sz, action)``: the lowest, deepest-bottom-left
position first (the placement module's own score), then at the same spot the largest
footprint (lying flat), the lowest height, and the lowest action index (deterministic).
Chosen over variants led by the resulting top height or by hollow cells under the item:
on 30 seeded episodes it gave the highest reorient-space utilization at buffers 1 and 5.

Policies carry ``faces``: the faces they use. Run them in an env with
``EnvConfig.faces = policy.faces`` so that the episode ends when none of *their* faces
fits (the ``evaluate`` and ``episode`` commands do this).
"""

from __future__ import annotations

import numpy as np

from step_sim.errors import InvalidActionError
from step_sim.packing.faces import FACES, N_FACES, PRINCIPAL_FACES


def space_score(env, action: int) -> tuple:
    """Space score of a valid action (see module docstring); lower is better."""
    p = env.unwrapped.proposal(action)
    sx, sy, sz = p.size
    return (p.key, -(sx * sy), sz, action)


def _space_order(env, valid: np.ndarray) -> np.ndarray:
    """``valid`` sorted by :func:`space_score`, vectorized."""
    env = env.unwrapped  # gymnasium wrappers hide the env's arrays
    rows = env._rows[valid]
    keys = env._keys[valid]
    area = rows[:, 0] * rows[:, 1]
    return valid[np.lexsort((valid, rows[:, 2], -area, keys))]


_ALLOWED: dict[tuple[tuple[str, ...], int], np.ndarray] = {}


def _valid(obs: dict, faces: tuple[str, ...]) -> np.ndarray:
    mask = np.asarray(obs["action_mask"])
    allowed = _ALLOWED.get((faces, len(mask)))
    if allowed is None:
        allowed = np.array([f in faces for f in FACES] * (len(mask) // N_FACES), dtype=bool)
        _ALLOWED[(faces, len(mask))] = allowed
    valid = np.flatnonzero(allowed & (mask != 0))
    if valid.size == 0:
        raise InvalidActionError(
            f"no valid action among faces {faces}: the episode is over or those faces do not fit"
        )
    return valid


class RandomPolicy:
    """Uniform over the valid item-faces."""

    name = "random"
    faces = FACES

    def __init__(self, **_: object) -> None:
        self.rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def act(self, env, obs: dict, preference=None) -> int:
        valid = _valid(obs, FACES)
        return int(valid[self.rng.integers(len(valid))])  # same draws as rng.choice(valid)


class _ScorePolicy:
    """Picks the valid action (over ``faces``) with the smallest ``score(env, a)``."""

    name = ""
    faces: tuple[str, ...] = FACES

    def __init__(self, **_: object) -> None:
        pass

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def act(self, env, obs: dict, preference=None) -> int:
        return int(_space_order(env, _valid(obs, self.faces))[0])


class TopFaceSpacePolicy(_ScorePolicy):
    name = "top-face-space"
    faces = ("top",)


class ReorientSpacePolicy(_ScorePolicy):
    name = "reorient-space"
    faces = PRINCIPAL_FACES


class ReorientTimePolicy(_ScorePolicy):
    name = "reorient-time"
    faces = FACES

    def act(self, env, obs: dict, preference=None) -> int:
        valid = _space_order(env, _valid(obs, self.faces))
        costs = env.unwrapped._costs[valid]
        return int(valid[np.flatnonzero(costs == costs.min())[0]])

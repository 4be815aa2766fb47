"""Cheap lookahead teacher for the behaviour-cloning warm start.

For each feasible item-face action the teacher steps a snapshot of the env and scores

    w_space * (dv + future_space) + w_time * (r_time + future_time)

where dv is the placed volume share, r_time = -time_cost / scale, and the "future" terms
are the best scalarized immediate reward among the actions feasible *after* the step
(read off the next observation, no further env steps; 0 if the episode would end, which
is what makes the teacher avoid dead ends). A small penalty on the placed item's top
height prefers flat, low fills. The teacher sees the next arriving item (privileged
information); that is fine for a teacher, the student only sees its own observation.
``horizon`` > 1 repeats the search greedily along the teacher's own best path.
"""

from __future__ import annotations

import numpy as np

HEIGHT_PENALTY = 0.01
"""Per-unit-of-relative-top-height penalty (in space-reward units); tuned on 20 episodes."""


def _immediate(obs: dict, w: np.ndarray, bin_volume: float, scale: float) -> np.ndarray:
    """Scalarized immediate reward of every item-face in ``obs`` (-inf where masked)."""
    faces = obs["item_faces"]
    vol = np.prod(faces[:, :3], axis=1) / bin_volume
    top = (faces[:, 5] + faces[:, 2]) / 10.0
    score = w[0] * (vol - HEIGHT_PENALTY * top) - w[1] * obs["time_costs"][:, 0] / scale
    return np.where(obs["action_mask"] > 0, score, -np.inf)


def teacher_scores(env, obs: dict, w: np.ndarray, horizon: int = 1) -> np.ndarray:
    """Lookahead score of every action (-inf where masked)."""
    w = np.asarray(w, np.float64)
    bin_volume = float(np.prod(env.bin.size))
    scale = float(env.cost_model.scale)
    base = _immediate(obs, w, bin_volume, scale)
    scores = np.full(len(base), -np.inf)
    snap = env.snapshot()
    for a in np.flatnonzero(obs["action_mask"] > 0):
        next_obs, _, term, trunc, _ = env.step(int(a))
        future = 0.0
        if not (term or trunc) and next_obs["action_mask"].sum() > 0:
            nxt = _immediate(next_obs, w, bin_volume, scale)
            if horizon > 1:
                future = float(np.max(teacher_scores(env, next_obs, w, horizon - 1)))
            else:
                future = float(np.max(nxt))
        scores[a] = base[a] + future
        env.restore(snap)
    return scores


def teacher_action(env, obs: dict, w: np.ndarray, horizon: int = 1) -> int:
    return int(np.argmax(teacher_scores(env, obs, w, horizon)))


class TeacherPolicy:
    """The teacher as a registry-style policy (for evaluating it)."""

    name = "teacher"

    def __init__(self, horizon: int = 1, **_: object):
        self.horizon = horizon

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def act(self, env, obs: dict, preference: np.ndarray) -> int:
        return teacher_action(env, obs, preference, self.horizon)

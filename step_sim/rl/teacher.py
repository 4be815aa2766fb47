"""Cheap lookahead teacher for the behaviour-cloning warm start.

For each feasible item-face action the teacher steps a snapshot of the env and scores

    w_space * (dv + future_space) + w_time * (r_time + future_time)

where dv is the placed volume share minus penalties for the empty cells trapped under
the item (WASTE_WEIGHT x their volume share) and for its top height (HEIGHT_PENALTY x
top / H), plus, optionally, its side contact (``contact_weight`` x its cell faces' share),
r_time = -time_cost / scale, and the "future" terms
are the best scalarized immediate reward among the actions feasible *after* the step
(read off the next observation, no further env steps; 0 if the episode would end, which
is what makes the teacher avoid dead ends). ``horizon`` > 1 recurses (a full tree of that
depth); ``horizon`` 0 scores the immediate term only.

By default the lookahead sees the item that arrives after its step (privileged; the
session-2 DAgger runs used it). ``see_next=False`` hides every arrival during the search,
so the score depends only on what the student observes; that is the ``lookahead`` policy,
the teacher of the shipped step-features run and the search of ``step-search``.
"""

from __future__ import annotations

import numpy as np

from step_sim.errors import ConfigError
from step_sim.packing._linear_kernel import KEY_SCALE
from step_sim.packing.faces import N_FACES
from step_sim.packing.placement import side_contact

WASTE_WEIGHT = 3.0
"""Trapped empty volume counts this many times its volume share against the space reward."""
HEIGHT_PENALTY = 0.02
"""Penalty per unit of relative top height (z + sz) / H, in space-reward units. Both
weights are tuned on the heuristic placement (seeds of SeedSequence(999), never the
evaluation seeds); the `contact` placement, which already minimizes the hollow cells,
takes a waste weight of 1 (``waste_weight``). The tuning runs are in the commit history."""


CONTACT_WEIGHT = 3.0
"""Side-contact weight of the ``lookahead`` / ``step-search`` searches and of the DAgger
teacher of config ``step-lookahead``, tuned on the tuning seeds (SeedSequence(999),
contact placement, no privileged item), where it moves the whole front out. The contact
term enlarges the space score, so the preference that reaches a given time moves down."""


KEY_UNIT = 400.0
"""Placement-score units per space-reward unit of the key teacher (``key_unit``): minimizing
``key + lambda * time`` over the faces, with lambda = (w_time / w_space) * KEY_UNIT / the
cost scale. 400 puts w_space 0.95 at lambda 2.8 on the assigned costs (scale 7), inside
the range the buffer-1 tuning episodes (SeedSequence(999), `cem`) found best."""


def _immediate(
    env,
    obs: dict,
    w: np.ndarray,
    bin_volume: float,
    scale: float,
    waste_weight: float,
    contact_weight: float = 0.0,
    key_unit: float = 0.0,
) -> np.ndarray:
    """Scalarized immediate score of every item-face in ``obs`` (-inf where masked);
    ``key_unit`` > 0: the space term is minus the placement module's key over ``key_unit``
    (see :data:`KEY_UNIT`) instead of the volume, waste, height and contact terms."""
    faces = obs["item_faces"]
    h = env.bin.heightmap
    height = float(env.bin.size[2])
    valid = np.flatnonzero(obs["action_mask"] > 0)
    space = np.zeros(len(faces))
    if key_unit > 0:
        keys = env.proposal_keys.astype(np.float64)
        space[valid] = -keys[valid] / (KEY_SCALE * key_unit)
    for a in valid if key_unit <= 0 else ():
        sx, sy, sz, x, y, z = (int(v) for v in faces[a, :6])
        waste = float((z - h[x : x + sx, y : y + sy]).sum())
        space[a] = (sx * sy * sz - waste_weight * waste) / bin_volume
        space[a] -= HEIGHT_PENALTY * (z + sz) / height
        if contact_weight:
            space[a] += contact_weight * side_contact(h, (sx, sy, sz), (x, y, z)) / bin_volume
    score = w[0] * space - w[1] * obs["time_costs"][:, 0] / scale
    return np.where(obs["action_mask"] > 0, score, -np.inf)


def hide_arrival(env, obs: dict, n: int = 1) -> dict:
    """``obs`` with the items that arrived in the last ``n`` steps masked out: the buffer
    keeps arrival order, so they are its last ``n`` slots."""
    mask = obs["action_mask"].copy()
    mask[N_FACES * max(0, len(env.buffer) - n) : N_FACES * len(env.buffer)] = 0
    return {**obs, "action_mask": mask}


def teacher_scores(
    env,
    obs: dict,
    w: np.ndarray,
    horizon: int = 1,
    waste_weight: float = WASTE_WEIGHT,
    see_next: bool = True,
    actions: np.ndarray | None = None,
    contact_weight: float = 0.0,
    key_unit: float = 0.0,
    _depth: int = 0,
) -> np.ndarray:
    """Lookahead score of every action (-inf where masked). ``see_next`` False: the
    lookahead only uses the items already in the buffer (no privileged information).
    ``actions``: search only these root actions (the others score -inf).
    ``contact_weight``: side contact (cell faces) counts this many times its volume share
    for the space score (0 in the shipped DAgger runs; see :data:`CONTACT_WEIGHT`).
    ``key_unit`` > 0: the space score is the placement module's key (:func:`_immediate`),
    without lookahead only (``horizon`` 0): keys of different bins do not compare."""
    if key_unit > 0 and horizon > 0:
        raise ConfigError(f"the key teacher (key_unit={key_unit}) scores without lookahead: "
                          f"horizon must be 0, got {horizon}")  # fmt: skip
    w = np.asarray(w, np.float64)
    bin_volume = float(np.prod(env.bin.size))
    scale = float(env.cost_model.scale)
    base = _immediate(env, obs, w, bin_volume, scale, waste_weight, contact_weight, key_unit)
    if horizon <= 0:  # no lookahead: ~25x cheaper at k = 5, about 1 util point worse
        if actions is None:
            return base
        only = np.full(len(base), -np.inf)
        only[actions] = base[actions]
        return only
    scores = np.full(len(base), -np.inf)
    snap = env.snapshot()
    roots = np.flatnonzero(obs["action_mask"] > 0) if actions is None else actions
    for a in roots:
        next_obs, _, term, trunc, _ = env.step(int(a))
        if not see_next:  # the items of the `_depth + 1` steps taken so far are unknown
            next_obs = hide_arrival(env, next_obs, _depth + 1)
        future = 0.0
        if not (term or trunc) and next_obs["action_mask"].sum() > 0:
            if horizon > 1:
                nxt = teacher_scores(
                    env, next_obs, w, horizon - 1, waste_weight, see_next,
                    contact_weight=contact_weight, _depth=_depth + 1,
                )  # fmt: skip
            else:
                nxt = _immediate(env, next_obs, w, bin_volume, scale, waste_weight, contact_weight)
            future = float(np.max(nxt))
        scores[a] = base[a] + future
        env.restore(snap)
    return scores


def teacher_action(env, obs: dict, w: np.ndarray, **search) -> int:
    """The best-scoring action; ``search``: the keyword arguments of :func:`teacher_scores`."""
    return int(np.argmax(teacher_scores(env, obs, w, **search)))


def teacher_targets(env, obs: dict, w: np.ndarray, **search) -> np.ndarray:
    """int8 mask of the actions tied for the best teacher score (``search`` as in
    :func:`teacher_action`).

    Ties are common (front and back of an item place the same size; identical items),
    and a permutation-equivariant student cannot learn an index tie-break, so the BC loss
    accepts any tied action (see :func:`step_sim.rl.moppo.bc_update`)."""
    scores = teacher_scores(env, obs, w, **search)
    return (scores >= scores.max() - 1e-9).astype(np.int8)


def default_waste_weight(placement_name: str) -> float:
    """The tuned waste weight for a placement module: 1 on `contact` (and its tool-aware
    variant), :data:`WASTE_WEIGHT` otherwise (see the module docstring)."""
    return 1.0 if placement_name.startswith("contact") else WASTE_WEIGHT


class TeacherPolicy:
    """The teacher as a registry policy (``step-sim evaluate --policy teacher``), to compare
    the student with what it imitates. It sees the next arriving item (privileged), so its
    rows are a reference, not a competitor. ``waste_weight`` None: the tuned value for the
    env's placement module. ``key_unit`` > 0 (with ``horizon`` 0): the key teacher of the
    k = 1 DAgger runs (:data:`KEY_UNIT`), which sees nothing beyond the buffer."""

    name = "teacher"

    def __init__(
        self,
        horizon: int = 1,
        waste_weight: float | None = None,
        see_next: bool = True,
        contact_weight: float = 0.0,
        key_unit: float = 0.0,
        **_: object,
    ):
        self.horizon = horizon
        self.waste_weight = waste_weight
        self.see_next = see_next
        self.contact_weight = contact_weight
        self.key_unit = float(key_unit)

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def act(self, env, obs: dict, preference: np.ndarray) -> int:
        ww = self.waste_weight
        if ww is None:
            ww = default_waste_weight(env.placement.name)
        return teacher_action(
            env, obs, preference, horizon=self.horizon, waste_weight=ww,
            see_next=self.see_next, contact_weight=self.contact_weight, key_unit=self.key_unit,
        )  # fmt: skip


class LookaheadPolicy(TeacherPolicy):
    """The teacher's search without privileged information (``step-sim evaluate --policy
    lookahead``): its lookahead only uses items already in the buffer. A non-learned search
    baseline; at k = 1 it has nothing to look ahead at and scores the immediate term."""

    name = "lookahead"

    def __init__(
        self,
        horizon: int = 1,
        waste_weight: float | None = None,
        contact_weight: float = CONTACT_WEIGHT,
        **_: object,
    ):
        super().__init__(horizon, waste_weight, see_next=False, contact_weight=contact_weight)

"""Creep trials: do the boxes the cell carries only at a creep stay in the cups?

The load check's creep (``step_sim.control.speed.creep``) carries a grip that misses safety
factor 1 at the ladder's bottom rung (0.95 m/s^2) at the largest tool acceleration down to
``CREEP_A_TOOL`` at which it reaches it, and the grid's grip filter
(``control.grip_check.CellGripFilter.allowed``) offers an item's faces at a creep where
none of the policy's faces is carried at ladder speed. The trials find such item-faces in
the default item stream, for a policy of every face and a top-face-only one, and carry
each once by the episode's executor (load rule on, retries as in an episode, planned for a
creep: ``Executor.execute(creep=True)``) from the belt to a random free-floor cell, in a
cell of its own (``trial.env_for``: every face in the face's surface category). A trial
counts as carried when its box left the belt and as dropped when suction was lost.
"""

from __future__ import annotations

import time

import numpy as np

CREEP_SEED_CHILDREN = 2
"""``SeedSequence(seed).spawn`` children: the item stream's, then the floor cells'."""


def unlocked_faces(item, grip) -> list[str]:
    """The faces of ``item`` the grip filter ``grip`` (a ``CellGripFilter``) offers only at
    a creep: to a policy of every face (no face of it carried at ladder speed) or to a
    top-face-only one (its top not carried at ladder speed)."""
    from step_sim.cartons import FACES

    top = frozenset({"top"})
    if grip.at_speed(item, top):
        return []  # top at speed: neither policy creeps (cheap, and most items stop here)
    out = set(grip.carried(item, top))
    if not grip.at_speed(item, frozenset(FACES)):
        out |= grip.carried(item, frozenset(FACES))
    return sorted(out)


def creep_plan(items: int, trials: int, seed: int) -> list[dict]:
    """The seeded creep trials: the first ``trials`` item-faces :func:`unlocked_faces`
    finds among ``items`` boxes of the default stream, each with a free-floor cell."""
    from step_sim.calibrate.plan import floor_position, planned_trial
    from step_sim.control.grip_check import CellGripFilter
    from step_sim.errors import ConfigError
    from step_sim.packing import ItemSampler

    for name, v in (("items", items), ("trials", trials)):
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise ConfigError(f"creep {name} {v!r} must be an integer >= 1")
    stream, cells = np.random.SeedSequence(seed).spawn(CREEP_SEED_CHILDREN)
    sampler = ItemSampler(low=1, high=5, rng=np.random.default_rng(stream))
    rng = np.random.default_rng(cells)
    grip = CellGripFilter(creep=True)
    out = []
    for _ in range(items):
        item = sampler.next()
        for face in unlocked_faces(item, grip):
            dims = tuple(int(d) for d in item.dims)
            pos = floor_position(rng, face, dims)
            out.append(planned_trial(face, int(item.surfaces[face]), 0, dims, pos, box=item.id))
            if len(out) == trials:
                return out
    return out


def run_creep_trial(trial: dict) -> dict:
    """One creep trial in a fresh episode of its cell: the trial plus what happened."""
    from step_sim.calibrate.trial import env_for, execute_trial
    from step_sim.control.outcome import Outcome

    t0 = time.time()
    env = env_for(trial["dims"], trial["category"])
    m, _ = execute_trial(env, trial, creep=True)
    lost = m.outcome is Outcome.SUCTION_LOST or Outcome.SUCTION_LOST in m.attempts
    return {
        **trial,
        "outcome": m.outcome.value,
        "placed": bool(m.released),
        "carried": not (m.outcome.planning and not m.attempts),
        "dropped": bool(lost),
        "a_tool": round(float(m.a_tool), 4) if m.released else None,
        "factor": round(float(m.safety_factor), 3) if m.released else None,
        "transport_s": round(float(m.transport_s), 2) if m.released else None,
        "retries": int(m.retries),
        "wall_s": round(time.time() - t0, 2),
    }

"""What the join decides before an episode's loop starts: which boxes the physics cell is
built with (the join hands the cell its box list) and the speed level each action starts at.

MuJoCo cannot add bodies at run time, so the cell's model holds a fixed list of boxes,
drawn up front from the episode's own seeded item stream: the k items in the buffer at
reset and the next :data:`CELL_ITEMS` of its bin (or the spec's ``max_items``). No open-loop grid
episode is played to size the cell. An episode that would need more boxes than the cell
holds stops there and says so in the record (``sim.stopped``, a non-null string), and
``evaluate --sim`` counts such episodes in its row: it never runs out silently.
"""

from __future__ import annotations

import numpy as np

from step_sim.episode_checks import START_RULES
from step_sim.episodes import cost_model_spec
from step_sim.errors import ConfigError, unknown_name

CELL_ITEMS = {"paper": 64, "whole": 96}
"""Actions a physics episode may take (boxes built beyond the first k), per packing bin
(``step_sim.bins``). Paper's bin: grid-only episodes at k = 3 on the physics placements
(seed 0, episodes 0-19) took at most 41 items (``reorient-space``, heuristic-tool; mean
31.9), 35 (``top-face-space``; mean 27.5) and 37 (``step``, contact-tool; mean 30.3);
closed loop, withdrawn boxes free grid space and an episode may take more (the longest in
experiments/results/physics_episodes.md took 52 actions). Whole bin: the same grid-only
episodes took at most 66 (mean 50.2), 66 (mean 45.8) and 67 (``step-measured-slot``; mean
50.4), so 96 keeps the same margin. Every box costs model build and stepping time: 500
physics steps of the cell took 0.075 s with 60 boxes and 0.116 s with 90 (one run each,
this machine)."""


def box_specs(items, cell_m: float = 0.08) -> list:
    """``sim.BoxSpec`` per packing-core item (id, dims, surfaces), in stream order."""
    from step_sim.sim.boxes import BoxSpec

    return [BoxSpec.from_item(it, cell_m) for it in items]


def episode_items(env, n: int) -> list:
    """The buffer of a freshly reset env plus the next ``n`` items of its stream that it
    will take into its buffer (the env's own stream is not advanced: a copy is drawn from;
    items its ``face_filter`` sends down the reject lane on arrival never reach the cell)."""
    from step_sim.packing.face_filter import MAX_DIVERTED_IN_A_ROW

    stream = env.sampler.copy()
    out, refused = list(env.buffer), 0
    while len(out) < len(env.buffer) + n:
        item = stream.next()
        if env.cell_faces(item):
            out.append(item)
            refused = 0
        elif (refused := refused + 1) >= MAX_DIVERTED_IN_A_ROW:
            raise ConfigError(f"the cell can carry none of {refused} items in a row")
    return out


def stream_specs(seed: int, n: int, low: int = 1, high: int = 5) -> list:
    """``n`` box specs from a seeded packing-core item stream (for cells shown without an
    episode, e.g. ``step-sim render``)."""
    from step_sim.packing import ItemSampler

    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    sampler = ItemSampler(low=low, high=high, rng=rng)
    return box_specs([sampler.next() for _ in range(n)])


DROP_BOUND = 0.02
"""The ``wilson`` start rule's bound on the upper 95 % Wilson limit of a level's drop
(first-attempt failure) rate. With no failure in n trials that limit is z^2 / (n + z^2),
so a level qualifies only after n >= 189 clean trials (0/189: 0.0199)."""


def wilson_level(levels: dict) -> int | None:
    """The ``wilson`` rule on one table cell's ``levels`` ({level: {"n", "fails" or
    "fail_rate"}}): the fastest level whose upper 95 % Wilson bound on the first-attempt
    failure rate is <= :data:`DROP_BOUND`; where none is, the level with the lowest upper
    bound (the best-evidenced safe one; ties to the faster). None without per-level data.
    """
    from step_sim.stats import wilson

    upper = {}
    for lv, row in levels.items():
        n = int(row.get("n", 0))
        if n < 1:
            continue
        # tables before the counts were written keep fail_rate = fails / n (4 decimals)
        fails = row.get("fails", round(float(row.get("fail_rate", 1.0)) * n))
        upper[int(lv)] = wilson(int(fails), n).hi
    if not upper:
        return None
    safe = [lv for lv, hi in upper.items() if hi <= DROP_BOUND]
    return min(safe) if safe else min(upper, key=lambda lv: (upper[lv], lv))


def drop_start_levels(path) -> dict[tuple[int, str], int]:
    """(surface category, mass class) -> the certified start level of a table's
    ``drops.start`` block (``calibrate --drops-for TABLE --start-carries N``); a one-line
    ``ConfigError`` where the table has none."""
    from step_sim.cartons import MASS_CLASSES, SURFACES
    from step_sim.control.speed import speed_level
    from step_sim.files import read_json

    table = read_json(path, "drop-floor table")
    start = table.get("drops", {}).get("start") if isinstance(table, dict) else None
    if not isinstance(start, dict) or not isinstance(start.get("cells"), dict):
        raise ConfigError(
            f"{path}: no certified start levels (drops.start); write them with "
            "'step-sim calibrate --drops-for TABLE --start-carries 189', or pass none"
        )
    out = {}
    for cat, surface in enumerate(SURFACES):
        for cls in MASS_CLASSES:
            cell = start["cells"].get(surface, {}).get(cls)
            if cell is None:
                raise ConfigError(f"{path}: drops.start lacks {surface} / {cls}")
            out[(cat, cls)] = speed_level(int(cell["level"])).index
    return out


def start_levels(cost_model: str | None, rule: str = "wilson") -> dict[tuple[str, int], int]:
    """(face, surface category) -> the speed level to start an action at.

    ``rule`` "wilson" (the default): :func:`wilson_level` on the cell's per-level figures
    (a start level's drop rate bounded with 95 % confidence, not its point estimate); a
    cell without per-level data falls back to ``speed_level`` as "fastest-mean" does.
    "fastest-mean": the level a calibrated table states as fastest on average once
    retries are counted (``speed_level``). "no-fail": the fastest measured level whose
    first attempts never failed in calibration (else the one failing least), for
    closed-loop episodes, where a box torn off in the air rarely comes back (the re-pick
    from where it fell fails) and costs more than the table's retry accounting says.
    The start level is a lower bound: the executor carries a load at the fastest level
    its seal holds with the safety factor (``ExecutorConfig.load_speed``). With the
    assigned cost model there is no measurement, so every action starts at the fastest
    level (0) and retries walk down the ladder.
    """
    if rule not in START_RULES:
        raise unknown_name("start-level rule", rule, START_RULES)
    if cost_model in (None, "assigned"):
        return {}
    from step_sim.packing import FACES, make_cost_model

    table = make_cost_model(cost_model_spec(cost_model))
    levels = {}
    for face in FACES:
        for cat in range(3):
            cell = table.data["faces"][face][str(cat)]
            level = cell.get("speed_level")
            per = cell.get("levels") or {}
            if rule == "no-fail" and per:
                level = min(per, key=lambda lv: (per[lv].get("fail_rate", 1.0), int(lv)))
            elif rule == "wilson" and wilson_level(per) is not None:
                level = wilson_level(per)
            if level is not None:
                levels[(face, cat)] = int(float(level))
    return levels

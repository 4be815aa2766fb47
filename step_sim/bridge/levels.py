"""The speed level each physics action starts at, from a calibrated cost table."""

from __future__ import annotations

from step_sim.episodes import START_RULES, cost_model_spec
from step_sim.errors import unknown_name


def start_levels(cost_model: str | None, rule: str = "fastest-mean") -> dict[tuple[str, int], int]:
    """(face, surface category) -> the speed level to start an action at.

    ``rule`` "fastest-mean": the level a calibrated table states as fastest on average
    once retries are counted (``speed_level``). "no-fail": the fastest measured level
    whose first attempts never failed in calibration (else the one failing least), for
    closed-loop episodes, where a box torn off in the air rarely comes back (the re-pick
    from where it fell fails) and costs more than the table's retry accounting says.
    With the assigned cost model there is no measurement, so every action starts at the
    fastest level (0) and retries walk down the ladder.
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
            if level is not None:
                levels[(face, cat)] = int(float(level))
    return levels

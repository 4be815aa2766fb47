"""Start speed levels from a calibrated table."""

import json
from pathlib import Path

import pytest

from step_sim.bridge.levels import start_levels

TABLE = Path(__file__).resolve().parents[2] / "assets" / "costs" / "measured.json"


def test_start_levels_follow_the_calibrated_table():
    table = TABLE
    data = json.loads(table.read_text())
    levels = start_levels(str(table))
    assert len(levels) == 15
    for (face, cat), level in levels.items():
        assert level == int(data["faces"][face][str(cat)]["speed_level"])
    assert start_levels(f"table:{table}") == levels
    assert start_levels("assigned") == {}  # no measurement: start at the fastest level


def test_no_fail_start_levels_pick_the_fastest_level_that_never_failed():
    from step_sim.errors import UnknownNameError

    table = TABLE
    data = json.loads(table.read_text())
    mean = start_levels(str(table))
    safe = start_levels(str(table), "no-fail")
    assert set(safe) == set(mean)
    for (face, cat), level in safe.items():
        per = data["faces"][face][str(cat)]["levels"]
        rates = {int(lv): v["fail_rate"] for lv, v in per.items()}
        assert rates[level] == min(rates.values())
        assert all(lv > level for lv, r in rates.items() if r == rates[level] and lv != level)
        assert rates[level] <= rates.get(mean[(face, cat)], 1.0)
    with pytest.raises(UnknownNameError, match="start-level rule"):
        start_levels(str(table), "fastest")

"""The cell's box list comes from the episode's own stream, drawn by the join; start
levels come from the calibrated table."""

import json
from pathlib import Path

import pytest

from step_sim.bridge.setup import box_specs, episode_items, start_levels, stream_specs
from step_sim.episodes import EpisodeSpec


def test_stream_specs_are_seeded():
    a, b, c = stream_specs(7, 10), stream_specs(7, 10), stream_specs(8, 10)
    assert [s.dims for s in a] == [s.dims for s in b] != [s.dims for s in c]
    assert [s.item_id for s in a] == list(range(10))


def test_episode_items_are_the_buffer_then_the_stream_without_advancing_it():
    ep = EpisodeSpec(policy="top-face-space", buffer_size=3, seed=2).build()
    ep.reset()
    items = episode_items(ep.env, 5)
    assert [it.id for it in items] == list(range(8))
    assert items[:3] == list(ep.env.buffer)
    assert episode_items(ep.env, 5) == items  # the env's own stream did not move
    specs = box_specs(items)
    assert [s.dims for s in specs] == [tuple(it.dims) for it in items]
    assert specs[4].surfaces == items[4].surfaces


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

"""The cell's box list comes from the episode's own stream, drawn by the join; start
levels come from the calibrated table."""

import json
from pathlib import Path

import pytest

from step_sim.bridge.setup import (
    DROP_BOUND,
    box_specs,
    episode_items,
    start_levels,
    stream_specs,
    wilson_level,
)
from step_sim.episode_checks import START_RULES
from step_sim.episodes import EpisodeSpec
from step_sim.packing import FACES
from step_sim.stats import wilson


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
    levels = start_levels(str(table), "fastest-mean")
    assert len(levels) == 15
    for (face, cat), level in levels.items():
        assert level == int(data["faces"][face][str(cat)]["speed_level"])
    assert start_levels(f"table:{table}", "fastest-mean") == levels
    assert start_levels("assigned") == {}  # no measurement: start at the fastest level


def test_no_fail_start_levels_pick_the_fastest_level_that_never_failed():
    from step_sim.errors import UnknownNameError

    table = TABLE
    data = json.loads(table.read_text())
    mean = start_levels(str(table), "fastest-mean")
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


def _level(n: int, fails: int) -> dict:
    return {"n": n, "fails": fails, "fail_rate": round(fails / n, 4)}


def test_wilson_rule_takes_the_fastest_level_bounded_below_two_percent():
    # 0 of 189 clean: upper bound 0.0199; 0 of 188: 0.0200 > DROP_BOUND
    assert wilson(0, 189).hi <= DROP_BOUND < wilson(0, 188).hi
    assert wilson_level({"0": _level(189, 0), "2": _level(300, 0)}) == 0
    assert wilson_level({"0": _level(188, 0), "2": _level(300, 0)}) == 2
    assert wilson_level({"0": _level(200, 10), "2": _level(400, 1), "4": _level(400, 0)}) == 2
    # none qualifies: the lowest upper bound, ties to the faster level
    assert wilson_level({"0": _level(20, 3), "2": _level(40, 0), "4": _level(20, 0)}) == 2
    assert wilson_level({"0": _level(20, 0), "2": _level(20, 5), "4": _level(20, 0)}) == 0
    # tables written before the counts: fails from fail_rate x n
    old = {"0": {"n": 4, "fail_rate": 0.25}, "2": {"n": 4, "fail_rate": 0.0}}
    assert wilson_level(old) == 2
    assert wilson_level({}) is None and wilson_level({"0": {"n": 0}}) is None


def test_wilson_is_the_default_rule_and_reads_a_hand_made_table(tmp_path):
    assert START_RULES[0] == "wilson" and EpisodeSpec().start_rule == "wilson"
    faces = {f: {str(c): {"mean": 5.0, "speed_level": 4.0} for c in range(3)} for f in FACES}
    faces["top"]["0"]["levels"] = {"0": _level(200, 0), "2": _level(200, 0)}
    faces["top"]["1"]["levels"] = {"0": _level(200, 30), "2": _level(250, 0)}
    faces["top"]["2"]["levels"] = {"0": _level(20, 4), "4": _level(20, 0)}
    path = tmp_path / "hand.json"
    path.write_text(json.dumps({"schema": "step-sim.costs/1", "units": "s", "faces": faces}))
    levels = start_levels(str(path))
    assert levels == start_levels(str(path), "wilson")
    assert (levels[("top", 0)], levels[("top", 1)], levels[("top", 2)]) == (0, 2, 4)
    # cells without per-level figures fall back to the table's speed_level
    assert {levels[(f, c)] for f in FACES[1:] for c in range(3)} == {4}
    assert start_levels(str(path), "fastest-mean")[("top", 0)] == 4

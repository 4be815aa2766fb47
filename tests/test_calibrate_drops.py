"""The drop-rate curve: its plan, its block and report, and one forced carry in physics."""

import pytest

from step_sim.calibrate.drops import (
    SURFACE_NAMES,
    drop_block,
    drop_plan,
    drop_report,
    run_drop_trial,
)
from step_sim.cartons import MASS_CLASSES
from step_sim.control.speed import SPEED_LADDER
from step_sim.errors import ConfigError


def test_the_plan_carries_each_box_at_every_level_and_surface():
    plan = drop_plan(2, 0)
    assert len(plan) == len(MASS_CLASSES) * 2 * 3 * len(SPEED_LADDER)
    assert plan == drop_plan(2, 0) and plan != drop_plan(2, 1)  # seeded
    boxes = {(t["mass_class"], t["box"]) for t in plan}
    for cls, b in boxes:  # paired: one box, one target, every level x surface
        runs = [t for t in plan if (t["mass_class"], t["box"]) == (cls, b)]
        assert len({(t["dims"], tuple(t["position"])) for t in runs}) == 1
        assert {(t["category"], t["level"]) for t in runs} == {
            (c, lv.index) for c in range(3) for lv in SPEED_LADDER
        }
    assert {t["face"] for t in plan} == {"top"}


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_a_bad_carry_count_is_refused(bad):
    with pytest.raises(ConfigError, match="drop carries"):
        drop_plan(bad, 0)


def _result(cat, cls, level, outcome):
    carried = outcome in ("placed", "suction_lost")
    return {"category": cat, "mass_class": cls, "level": level, "outcome": outcome,
            "carried": carried, "dropped": outcome == "suction_lost",
            "transport_s": 3.0 + level if outcome == "placed" else None}  # fmt: skip


def test_the_block_counts_drops_over_carries_with_their_interval():
    runs = [_result(1, "heavy", 0, "suction_lost")] * 3 + [_result(1, "heavy", 0, "placed")]
    runs += [_result(1, "heavy", 0, "weak_grip")] * 2  # not carried: out of the rate
    block = drop_block(runs, carries=6, seed=0, wall_s=1.0)
    cell = block["cells"]["taped"]["heavy"]["0"]
    assert (cell["trials"], cell["carried"], cell["drops"]) == (6, 4, 3)
    assert cell["rate"] == 0.75 and 0 < cell["ci95"][0] < 0.75 < cell["ci95"][1] < 1
    assert cell["transport_s"] == 3.0
    assert block["cells"]["smooth"]["light"]["3"]["carried"] == 0
    assert set(block["cells"]) == set(SURFACE_NAMES)
    text = drop_report({**block, "source": {**block["source"], "commit": "abc"}})
    assert "3/4" in text and "8 of 10" in text and "L0" in text


def test_a_forced_slow_carry_of_a_light_box_is_placed():
    light = next(t for t in drop_plan(1, 0) if t["mass_class"] == "light" and t["level"] == 5)
    r = run_drop_trial({**light, "category": 0})
    assert r["carried"] and not r["dropped"] and r["outcome"] == "placed"
    assert r["transport_s"] > 0


def test_the_shipped_seal_model_drops_a_heavy_labelled_box_at_speed_but_not_slowly():
    """Drops under the shipped seal model (not a forced weak one): a 5x5x4 labelled box
    of 9.9 kg carried by its top face is lost at level 1 and placed at level 4."""
    from step_sim.calibrate.plan import planned_trial

    base = planned_trial("top", 2, 1, (5, 5, 4), [5, 0, 0], box=0)
    fast = run_drop_trial(base)
    assert fast["carried"] and fast["dropped"] and fast["outcome"] == "suction_lost"
    slow = run_drop_trial({**base, "level": 4})
    assert slow["carried"] and not slow["dropped"] and slow["outcome"] == "placed"


def _curve(drops_at: dict, carried: int = 20) -> dict:
    """A drop block whose every cell carried ``carried`` boxes without a drop, but for
    ``drops_at`` {(surface, class, level): drops}."""
    cells = {
        s: {c: {str(lv.index): {"carried": carried, "drops": drops_at.get((s, c, lv.index), 0)}
                for lv in SPEED_LADDER} for c in MASS_CLASSES}
        for s in SURFACE_NAMES
    }  # fmt: skip
    return {"cells": cells}


def test_the_curve_level_is_the_fastest_from_which_nothing_slower_dropped():
    from step_sim.calibrate.drops import curve_level

    block = _curve({("taped", "medium", 0): 3, ("taped", "medium", 2): 1})
    assert curve_level(block["cells"]["taped"]["medium"]) == 3
    assert curve_level(block["cells"]["smooth"]["light"]) == 0
    bottom = _curve({("labeled", "heavy", len(SPEED_LADDER) - 1): 1})
    assert curve_level(bottom["cells"]["labeled"]["heavy"]) == len(SPEED_LADDER) - 1


def test_start_levels_are_certified_at_189_clean_carries_and_a_drop_moves_slower(monkeypatch):
    from step_sim.calibrate import drops, run

    # a fake cell: taped medium drops its 5th box carried at level 3, nothing else drops
    def fake_run_plan(plan, fn, what, workers, ray, log):
        out, seen = [], 0
        for t in plan:
            here = (t["category"], t["mass_class"], t["level"]) == (1, "medium", 3)
            seen += here
            out.append({**t, "carried": True, "dropped": here and seen == 5})
        return out, 0.0, "abc"

    monkeypatch.setattr(run, "run_plan", fake_run_plan)
    block = _curve({("taped", "medium", 2): 1})
    start, runs = drops.certify_start_levels(block, 0, 189, 1, None, lambda *_: None)
    assert start["bound"] == 0.02 and start["needed"] == 189
    smooth = start["cells"]["smooth"]["light"]
    assert (smooth["level"], smooth["carried"], smooth["drops"], smooth["certified"]) == (
        0, 189, 0, True)  # fmt: skip
    assert smooth["upper"] <= 0.02
    taped = start["cells"]["taped"]["medium"]
    assert taped["level"] == 4 and taped["certified"] and taped["carried"] == 189
    assert sum(r["level"] == 3 for r in runs if r["mass_class"] == "medium"
               and r["category"] == 1) == 169  # fmt: skip
    assert {r["stage"] for r in runs} == {"start"} and {r["face"] for r in runs} == {"top"}


def test_too_few_carries_are_reported_as_not_certified(monkeypatch):
    from step_sim.calibrate import drops, run

    monkeypatch.setattr(
        run,
        "run_plan",
        lambda plan, *a: (
            [{**t, "carried": True, "dropped": False} for t in plan],
            0.0,
            "abc",
        ),  # fmt: skip
    )
    start, _ = drops.certify_start_levels(_curve({}), 0, 30, 1, None, lambda *_: None)
    cell = start["cells"]["labeled"]["heavy"]
    assert cell["carried"] == 30 and not cell["certified"] and cell["upper"] > 0.02
    assert "| labeled | heavy | L0 | 0/30 |" in drop_report(
        {**_curve({}), "face": "top", "levels": [], "source": {}, "start": start}
    ).replace("\n", "\n")


def test_episodes_start_no_faster_than_the_drop_floor(tmp_path):
    from step_sim.bridge.setup import drop_start_levels
    from step_sim.episodes import DROP_FLOOR, EpisodeSpec
    from step_sim.files import write_json

    floor = drop_start_levels(DROP_FLOOR)
    assert set(floor) == {(c, m) for c in range(3) for m in MASS_CLASSES}
    bare = tmp_path / "no_start.json"
    write_json(bare, {"drops": {"cells": {}}})
    with pytest.raises(ConfigError, match="no certified start levels"):
        drop_start_levels(bare)
    with pytest.raises(ConfigError, match="drop floor"):
        EpisodeSpec(policy="reorient-space", task="pack_buffer3", drop_floor=tmp_path / "x.json")
    a = EpisodeSpec(policy="reorient-space", task="pack_buffer3")
    b = EpisodeSpec(policy="reorient-space", task="pack_buffer3", drop_floor=None)
    assert a.stem("heuristic-tool") != b.stem("heuristic-tool")  # the floor is an input


def test_a_drop_plan_at_a_seal_scale_plans_it_into_every_trial():
    plan = drop_plan(1, 0, seal_scale=0.7)
    assert {t["seal_scale"] for t in plan} == {0.7}
    assert [{k: v for k, v in t.items() if k != "seal_scale"} for t in plan] == drop_plan(1, 0)
    assert not any("seal_scale" in t for t in drop_plan(1, 0, seal_scale=1.0))
    with pytest.raises(ConfigError, match=r"seal scale 2.5 outside \(0, 2.222\]"):
        drop_plan(1, 0, seal_scale=2.5)


def test_the_curve_at_a_seal_scale_records_it_and_refuses_start_levels(monkeypatch):
    from step_sim.calibrate import drops, run

    seen = []

    def fake_run_plan(plan, fn, what, workers, ray, log):
        seen.extend(plan)
        return (
            [{**t, "carried": True, "dropped": False, "transport_s": 3.0} for t in plan],
            0.0,
            "abc",
        )

    monkeypatch.setattr(run, "run_plan", fake_run_plan)
    block, _ = drops.calibrate_drops(1, 0, 1, log=lambda *_: None, seal_scale=1.3)
    assert block["source"]["seal_scale"] == 1.3 and {t["seal_scale"] for t in seen} == {1.3}
    assert "times 1.3" in drop_report(block)
    shipped, _ = drops.calibrate_drops(1, 0, 1, log=lambda *_: None)
    assert "seal_scale" not in shipped["source"] and "times" not in drop_report(shipped)
    seen.clear()
    with pytest.raises(ConfigError, match="start levels are certified at the shipped seal"):
        drops.calibrate_drops(1, 0, 1, log=lambda *_: None, start_carries=189, seal_scale=0.7)
    assert not seen  # refused before any carry


def test_a_weaker_seal_drops_what_the_shipped_one_carries_slowly_and_a_stronger_holds_faster():
    """The 5x5x4 labelled box of the test above: placed at level 4 with the shipped seal,
    lost with the seal x 0.7; with the seal x 1.3 placed at level 2 already."""
    from step_sim.calibrate.plan import planned_trial

    base = planned_trial("top", 2, 4, (5, 5, 4), [5, 0, 0], box=0)
    weak = run_drop_trial({**base, "seal_scale": 0.7})
    assert weak["carried"] and weak["dropped"] and weak["seal_scale"] == 0.7
    strong = run_drop_trial({**base, "level": 2, "seal_scale": 1.3})
    assert strong["carried"] and strong["outcome"] == "placed"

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
    from step_sim.calibrate.plan import _trial

    base = _trial("top", 2, 1, (5, 5, 4), [5, 0, 0], box=0)
    fast = run_drop_trial(base)
    assert fast["carried"] and fast["dropped"] and fast["outcome"] == "suction_lost"
    slow = run_drop_trial({**base, "level": 4})
    assert slow["carried"] and not slow["dropped"] and slow["outcome"] == "placed"

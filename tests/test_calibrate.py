from pathlib import Path

import numpy as np
import pytest

from step_sim.calibrate import plan_trials, report_markdown, run_trial
from step_sim.control.cost_table import build_table
from step_sim.packing import PackingEnv, TableCost, make_item
from step_sim.packing.faces import placed_size

SHIPPED = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"


def test_trial_plan_is_seeded_and_covers_every_combination():
    a, b = plan_trials(2, seed=5), plan_trials(2, seed=5)
    assert a == b and a != plan_trials(2, seed=6)
    low = [t for t in a if t.get("size_class") == "low"]
    a = [t for t in a if t.get("size_class") is None]
    combos = {(t["face"], t["category"], t["level"]) for t in a}
    assert len(combos) == 5 * 3 * 3 and len(a) == 2 * len(combos)
    for t in a:  # every planned placement fits the 10 x 10 floor
        assert all(1 <= d <= 5 for d in t["dims"]) and t["position"][2] == 0
    # low-box trials: per side face 2 boxes one cell high x 3 categories at one level;
    # the main plan does not depend on them
    assert {(t["face"], t["category"]) for t in low} == {
        (f, c) for f in ("front", "back", "left", "right") for c in (0, 1, 2)
    }
    assert len(low) == 4 * 2 * 3 and {t["level"] for t in low} == {4}
    for t in low:
        sx, sy, _ = placed_size(tuple(t["dims"]), t["face"], False)
        assert t["dims"][2] == 1 and sy == 1  # the face is one cell high
        assert t["position"][0] + sx <= 10 and t["position"][1] + sy <= 10


def test_low_box_trials_go_into_their_own_block_and_change_the_cost():
    def trial(face, cat, placed, total, dims=(3, 3, 3), size_class=None):
        return {
            "face": face,
            "category": cat,
            "level": 0 if size_class is None else 4,
            "dims": dims,
            "total_s": total,
            "retries": 0,
            "placed": placed,
            "size_class": size_class,
        }

    main = [
        trial(f, c, True, 6.0) for f in ("top", "front", "back", "left", "right") for c in (0, 1, 2)
    ]
    main.append(trial("top", 0, True, 30.0))  # slowest completed action: the fallback
    low = [trial("left", c, False, 4.0, (4, 2, 1), "low") for c in (0, 1, 2)]
    table = build_table(main + low, {"seed": 0})
    assert table["faces"] == build_table(main, {"seed": 0})["faces"]
    entry = table["low_box_faces"]["faces"]["left"]["0"]
    assert table["low_box_faces"]["max_h_cells"] == 1
    assert entry["mean"] == pytest.approx(4.0 + 30.0) and entry["placed_rate"] == 0.0
    cost = TableCost(table)
    item = make_item(0, (4, 2, 1), dict.fromkeys(("top", "front", "back", "left", "right"), 0))
    # one cell wide but two high: the plate fits the face upright, the face row applies
    wide = make_item(1, (4, 1, 2), dict.fromkeys(("top", "front", "back", "left", "right"), 0))
    assert cost.time_cost(item, "left") == pytest.approx(34.0)
    assert cost.time_cost(wide, "left") == pytest.approx(6.0)
    assert cost.time_cost(item, "top") == pytest.approx(
        TableCost(build_table(main, {})).time_cost(item, "top")
    )


def test_shipped_table_loads_into_table_cost_and_changes_env_time_costs():
    table = TableCost.from_json(SHIPPED)
    assert table.scale > 0
    assigned = PackingEnv(buffer_size=3, cost_model="assigned")
    measured = PackingEnv(buffer_size=3, cost_model=f"table:{SHIPPED}")
    oa, _ = assigned.reset(seed=1)
    om, _ = measured.reset(seed=1)
    np.testing.assert_array_equal(oa["item_faces"], om["item_faces"])  # same items
    ta, tm = oa["time_costs"][oa["item_mask"] > 0], om["time_costs"][om["item_mask"] > 0]
    assert not np.allclose(ta, tm)
    assert np.all(tm > 0)  # seconds, every face costs time


def test_report_lists_paper_figures():
    trials = [
        {
            "face": f,
            "category": c,
            "level": 0,
            "total_s": 5.0,
            "transport_s": 3.0,
            "reorient_s": 1.0,
            "retries": 0,
            "placed": True,
            "failures": [],
        }
        for f in ("top", "front", "back", "left", "right")
        for c in (0, 1, 2)
    ]
    text = report_markdown(build_table(trials, {"seed": 0}), trials)
    assert "| back | 2 | 0 | 5.00 |" in text and text.count("| 100 |") == 3
    assert "| top | 0 | 0 | 5.00 | 0.00 | 0.00 | 0.00 | 1.00 | 3.00 | 1.00 | 3 |" in text


@pytest.mark.slow
def test_one_trial_runs_in_physics():
    (t,) = [
        x
        for x in plan_trials(1, seed=0)
        if x["face"] == "top" and x["category"] == 0 and x["level"] == 2
    ]
    res = run_trial(t)
    assert res["total_s"] > 0 and isinstance(res["placed"], bool)

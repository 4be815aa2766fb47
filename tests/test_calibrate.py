from pathlib import Path

import numpy as np
import pytest

from step_sim.calibrate import plan_trials, report_markdown, run_trial
from step_sim.control.cost_table import build_table
from step_sim.packing import PackingEnv, TableCost

SHIPPED = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"


def test_trial_plan_is_seeded_and_covers_every_combination():
    a, b = plan_trials(2, seed=5), plan_trials(2, seed=5)
    assert a == b and a != plan_trials(2, seed=6)
    combos = {(t["face"], t["category"], t["level"]) for t in a}
    assert len(combos) == 5 * 3 * 3 and len(a) == 2 * len(combos)
    for t in a:  # every planned placement fits the 10 x 10 floor
        assert all(1 <= d <= 5 for d in t["dims"]) and t["position"][2] == 0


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

import argparse
import json
from pathlib import Path

import numpy as np
import pytest

from step_sim import sim
from step_sim.bridge import (
    in_bin,
    obstacle_cells,
    placement_target,
    run_physics_episode,
    start_levels,
)
from step_sim.errors import SimulationError
from step_sim.packing import load_records, validate_record


@pytest.fixture(scope="module")
def task():
    spec = sim.BoxSpec(0, (3, 2, 1), dict.fromkeys(sim.FACES, 0))
    env = sim.load("pack_buffer1", 0, specs=[spec])
    env.reset()
    return env.task


@pytest.mark.parametrize(
    "face, rotated, size",
    [("top", False, [3, 2, 1]), ("front", True, [1, 3, 2]), ("left", False, [2, 1, 3])],
)
def test_grid_to_world_pose(task, face, rotated, size):
    centre, R, wall = placement_target(
        task, {"face": face, "rotated": rotated, "position": [1, 2, 0], "size": size}, (3, 2, 1)
    )
    # world extents of the rotated box = grid size in cells
    np.testing.assert_allclose(np.abs(R) @ [3, 2, 1], size)
    lo = task.bin.cell_to_world(1, 2, 0)
    np.testing.assert_allclose(centre, lo + np.array(size) * task.bin.cell_m / 2)
    assert wall > centre[2]


def test_size_mismatch_raises(task):
    with pytest.raises(SimulationError, match="does not match"):
        placement_target(
            task,
            {"face": "top", "rotated": False, "position": [0, 0, 0], "size": [2, 3, 1]},
            (3, 2, 1),
        )


def test_short_physics_episode_passes_validator(tmp_path):
    args = argparse.Namespace(
        policy="top-face-space",
        buffer=3,
        seed=3,
        out=tmp_path,
        task="pack_buffer3",
        video=None,
        preference=[0.5, 0.5],
        checkpoint=None,
        cost_model="assigned",
        max_items=1,
    )
    assert run_physics_episode(args) == 0
    (path,) = tmp_path.glob("*-sim.json")
    (rec,) = load_records(path)
    validate_record(rec)
    acts = rec["sim"]["actions"]
    # closed loop: the one action is a placement on target or a removed item, never lost
    entries = rec["placements"] + rec.get("removed", [])
    assert len(acts) == len(entries) == 1
    assert entries[0]["item"] == acts[0]["item"]
    assert entries[0]["time_cost"] == pytest.approx(acts[0]["total_s"], abs=1e-3)
    assert rec["total_time"] == pytest.approx(sum(e["time_cost"] for e in entries))
    assert rec["cost_model"]["name"] == "measured"
    assert (acts[0]["status"] == "placed") == bool(rec["placements"])
    assert rec["env"]["placement"] == "heuristic-tool"  # the default of physics episodes


def test_physics_episodes_plan_with_the_tool_aware_placement():
    from step_sim.bridge import _grid_args

    def args(**kw):
        base = dict(
            policy="top-face-space", buffer=3, seed=0, preference=[0.5, 0.5], cost_model="assigned"
        )
        return argparse.Namespace(**{**base, **kw})

    assert _grid_args(args(), 3).placement == "heuristic-tool"
    assert _grid_args(args(placement="contact"), 3).placement == "contact"  # --placement wins
    assert _grid_args(args(policy="step"), 3).placement == "contact-tool"  # trained: contact


class _Bin:
    origin = np.array([0.5, -0.56, 0.02])
    inner = np.array([0.92, 1.12, 0.80])
    cell_m = 0.08


def test_obstacle_cells_voxelize_outward_and_clip():
    b = _Bin()
    he = np.array([0.078, 0.118, 0.038])  # a 2 x 3 x 1 box less its 4 mm clearance
    # resting exactly on cells (1..3, 2..5, 0..1): the clearance does not spill over
    p = b.origin + np.array([2.0, 3.5, 0.5]) * b.cell_m
    assert obstacle_cells(b, (10, 10, 10), p, np.eye(3), he, False) == ((1, 2, 0), (3, 5, 1))
    # shifted by a third of a cell: it covers the cells it touches
    p2 = p + np.array([0.027, 0.0, 0.0])
    assert obstacle_cells(b, (10, 10, 10), p2, np.eye(3), he, False) == ((1, 2, 0), (4, 5, 1))
    # turned 90 deg about its centre: 3 x 2 cells wide, half-cell off the grid -> 4 x 3
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert obstacle_cells(b, (10, 10, 10), p, Rz, he, False) == ((0, 2, 0), (4, 5, 1))
    # tilted: the columns are blocked to the top
    assert obstacle_cells(b, (10, 10, 10), p, np.eye(3), he, True)[1][2] == 10
    # beyond the 10 x 10 grid (the bin has 11 x 14 cells): clipped, or None if all outside
    far = b.origin + np.array([10.6, 12.0, 0.5]) * b.cell_m
    assert obstacle_cells(b, (10, 10, 10), far, np.eye(3), he, False) is None
    assert in_bin(b, p) and not in_bin(b, p + [0.0, 0.0, 1.0]) and not in_bin(b, [-0.8, 0, 0.6])


def test_start_levels_follow_the_calibrated_table():
    table = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"
    data = json.loads(table.read_text())
    levels = start_levels(str(table))
    assert len(levels) == 15
    for (face, cat), level in levels.items():
        assert level == int(data["faces"][face][str(cat)]["speed_level"])
    assert start_levels(f"table:{table}") == levels
    assert start_levels("assigned") == {}  # no measurement: start at the fastest level


def test_no_fail_start_levels_pick_the_fastest_level_that_never_failed():
    from step_sim.errors import UnknownNameError

    table = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"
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

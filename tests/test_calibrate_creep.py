"""Creep trials (calibrate/creep.py): the item-faces offered only at a creep, carried."""

import pytest

from step_sim.calibrate.creep import creep_plan, run_creep_trial, unlocked_faces
from step_sim.control.grip_check import CellGripFilter
from step_sim.errors import ConfigError
from step_sim.packing import FACES, Item


def test_the_plan_is_seeded_and_holds_only_faces_offered_at_a_creep():
    plan = creep_plan(400, 4, seed=0)
    assert plan == creep_plan(400, 4, seed=0) and len(plan) == 4
    grip = CellGripFilter(creep=True)
    for t in plan:
        item = Item(0, t["dims"], dict.fromkeys(FACES, t["category"]))
        assert t["face"] in grip.carried(item) and t["face"] not in grip.at_speed(item)
    assert creep_plan(400, 4, seed=1) != plan


def test_a_box_with_a_face_at_speed_is_not_offered_a_creep():
    grip = CellGripFilter(creep=True)
    small = Item(0, (2, 2, 2), dict.fromkeys(FACES, 0))
    assert unlocked_faces(small, grip) == []
    # a heavy cube on a taped top: no face at ladder speed, its top at a creep
    cube = Item(1, (5, 5, 5), dict.fromkeys(FACES, 1))
    assert unlocked_faces(cube, grip) == ["top"]
    assert grip.allowed(cube) == frozenset({"top"}) and not grip.at_speed(cube)


@pytest.mark.parametrize("bad", [0, -1, 1.5, True])
def test_bad_counts_are_refused(bad):
    with pytest.raises(ConfigError, match="creep items"):
        creep_plan(bad, 1, 0)


def test_a_creep_trial_carries_its_box_slower_than_the_bottom_rung():
    from step_sim.control.speed import SPEED_LADDER

    trial = next(t for t in creep_plan(2000, 40, seed=0) if t["mass_class"] == "heavy")
    r = run_creep_trial(trial)
    assert r["placed"] and not r["dropped"] and r["carried"], r
    assert r["a_tool"] < SPEED_LADDER[-1].a_tool and r["factor"] >= 1.0

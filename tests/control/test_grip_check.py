"""The grid's mask of item-faces the cell's cups cannot hold (control.grip_check.CellGripFilter) agrees
with the executor's own refusal on boxes standing on the belt."""

import numpy as np
import pytest

from step_sim import sim
from step_sim.control.executor import Executor
from step_sim.control.grip_check import CellGripFilter
from step_sim.control.physics_cell import task_cell
from step_sim.episodes import EpisodeSpec
from step_sim.packing import FACES, Item

# a light flat labelled box (its one-cell-high sides take one row of cups on a labelled
# seal), a heavy taped cube, a small smooth cube
ITEMS = [
    Item(0, (1, 3, 1), dict.fromkeys(FACES, 2)),
    Item(1, (5, 5, 4), dict.fromkeys(FACES, 1)),
    Item(2, (2, 2, 2), dict.fromkeys(FACES, 0)),
]


@pytest.fixture(scope="module")
def belt():
    env = sim.load("pack_buffer3", 0, items=ITEMS)
    env.reset()
    return env, task_cell(env)


def _executor_holds(ex: Executor, box: int, face: str) -> bool:
    """Whether the executor's pick planner keeps any grasp candidate for the face."""
    ex.planner.box = box
    p_b, R_b = ex.cell.box_pose(box)
    he = ex.cell.box_half_extents(box)
    ex.planner.plan_failure_kind = None
    return bool(list(ex.planner.grasp_variants(face, p_b, R_b, he)))


def test_the_mask_is_the_executors_refusal(belt):
    env, cell = belt
    ex = Executor(cell)
    filt = CellGripFilter()
    refused = 0
    for item in ITEMS:
        box = next(b for b in env.task.slots if env.task.boxes[b].spec.item_id == item.id)
        allowed = filt.allowed(item)
        for face in ("top", "front", "back", "left", "right"):
            assert (face in allowed) == _executor_holds(ex, box, face), (item, face)
            refused += face not in allowed
    # the test means something: some faces are refused, the small smooth cube by none
    assert refused >= 2 and filt.allowed(ITEMS[2]) == frozenset(FACES)
    assert "front" not in filt.allowed(ITEMS[0])


def test_physics_specs_mask_and_grid_specs_do_not():
    spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", max_items=4)
    assert spec.build().env.config.face_filter is not None
    off = EpisodeSpec(policy="reorient-space", task="pack_buffer3", max_items=4, cell_faces=False)
    assert off.build().env.config.face_filter is None
    assert EpisodeSpec(policy="reorient-space").build().env.config.face_filter is None


def test_grid_twin_of_a_physics_spec_plays_only_faces_the_cell_can_carry():
    ep = EpisodeSpec(policy="reorient-space", task="pack_buffer3", seed=2).build()
    rec = ep.play_grid()
    filt = CellGripFilter()
    by_id = {it["id"]: it for it in rec["items"]}
    for p in rec["placements"]:
        it = by_id[p["item"]]
        assert p["face"] in filt.allowed(Item(it["id"], tuple(it["dims"]), it["surfaces"]))
    assert rec["env"]["face_filter"] == "cell-grip"
    assert np.isfinite(rec["utilization"])

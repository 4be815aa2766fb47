"""The slot reach check (control/slot_reach.py): asked by the executor's own planner on a
cell of its own, before the grid decides."""

import pytest

from step_sim.control.slot_reach import CellSlotReach
from step_sim.packing import FACES, make_item

# two boxes of whole-bin round 3 (held-out seed 0, reorient-space-contact): a slab whose
# 8 cm wide top no cup placement holds (refused by its left face from slot 2, episode 1)
# and a flat box the executor turned on the staging table (placed by its left face from
# slot 2, episode 0)
SLAB = make_item(6, (1, 5, 5), {"top": 1, "front": 1, "back": 2, "left": 1, "right": 1})
FLAT = make_item(11, (4, 4, 2), {"top": 2, "front": 2, "back": 2, "left": 0, "right": 0})


@pytest.fixture(scope="module")
def reach():
    return CellSlotReach("whole", "pack_buffer3")


def test_a_side_face_out_of_reach_with_no_staging_is_masked_in_that_slot_only(reach):
    assert "left" not in reach.allowed_at(SLAB, 2, frozenset(FACES))
    assert "left" in reach.allowed_at(SLAB, 0, frozenset(FACES))
    assert "top" in reach.allowed_at(SLAB, 2, frozenset(FACES))  # the reach map's part


def test_a_face_the_staging_table_makes_graspable_stays(reach):
    import mujoco

    from step_sim.control.slot_reach import SIDE_FACES

    assert "left" in reach.allowed_at(FLAT, 2, frozenset(FACES))
    # not directly: only the staging detour reaches it
    env, cell, executor = reach._cell(FLAT)
    env.task.feed_slot(env.physics, 2, 0, settled=True)
    mujoco.mj_forward(env.physics.model.ptr, env.physics.data.ptr)
    assert not executor.planner.can_grasp(0, "left", cell.arm_q())
    # only the faces asked come back, and the answers are kept per size, surface and slot
    assert reach.allowed_at(FLAT, 2, frozenset({"left"})) == {"left"}
    from step_sim.control.slot_reach import _ANSWERS

    keys = [k for k in _ANSWERS if k[3] == (4, 4, 2)]
    assert {k[6] for k in keys} <= set(SIDE_FACES)
    assert ("whole", "pack_buffer3", 1.0, (4, 4, 2), 0, 2, "left", 2) in keys


def test_an_answer_depends_on_its_key_alone(reach):
    from step_sim.control import slot_reach

    faces = frozenset(FACES)
    first = [reach.allowed_at(SLAB, s, faces) for s in (2, 0, 1)]
    slot_reach._ANSWERS.clear()
    slot_reach._CELLS.clear()  # a fresh reach cell, asked in another order
    again = [reach.allowed_at(SLAB, s, faces) for s in (1, 0, 2)][::-1]
    assert again == first  # slots 2, 0, 1 both times

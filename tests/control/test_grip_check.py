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


def _executor_holds(ex: Executor, box: int, face: str, creep: bool = False) -> bool:
    """Whether the executor's pick planner keeps any grasp candidate for the face (planning
    for a creep or not, as ``Executor.execute`` sets it)."""
    from step_sim.control.grip_check import BOTTOM_A_TOOL
    from step_sim.control.speed import CREEP_A_TOOL

    ex.planner.carry_floor = CREEP_A_TOOL if creep else BOTTOM_A_TOOL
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
        carried, at_speed = filt.carried(item), filt.at_speed(item)
        for face in ("top", "front", "back", "left", "right"):
            # the executor keeps candidates that hold at the grasp and tool down; the mask
            # asks more (the whole turn to every place orientation): it never allows what
            # the executor drops, and on these boxes drops nothing the executor keeps
            assert (face in at_speed) == _executor_holds(ex, box, face), (item, face)
            assert (face in carried) == _executor_holds(ex, box, face, creep=True), (item, face)
            refused += face not in carried
        # the grid is offered the faces carried at ladder speed, the creep only without one
        assert filt.allowed(item) == at_speed
        assert CellGripFilter(creep=True).allowed(item) == (at_speed or carried)
    # the test means something: some faces are refused, the small smooth cube by none
    assert refused >= 2 and filt.allowed(ITEMS[2]) == frozenset(FACES)
    assert "front" not in filt.allowed(ITEMS[0])


def test_physics_specs_mask_and_grid_specs_do_not():
    spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", max_items=4)
    assert spec.build().env.config.face_filter is not None
    off = EpisodeSpec(policy="reorient-space", task="pack_buffer3", max_items=4, cell_faces=False)
    assert off.build().env.config.face_filter is None
    assert EpisodeSpec(policy="reorient-space").build().env.config.face_filter is None
    # the creep is the default, and a spec with it names it in its inputs (its record
    # names); one without it keeps the names of the records played before it was
    assert spec.build().env.config.face_filter.creep
    off = EpisodeSpec(policy="reorient-space", task="pack_buffer3", max_items=4, cell_creep=False)
    assert not off.build().env.config.face_filter.creep
    assert spec.inputs("contact-tool")["cell_creep"] and "cell_creep" not in off.inputs("x")


def test_grid_twin_of_a_physics_spec_plays_only_faces_the_cell_can_carry():
    # the grip mask alone (the reach check is tests/control/test_slot_reach.py's)
    spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", seed=2, cell_reach=False)
    rec = spec.build().play_grid()
    filt = CellGripFilter(creep=True)  # the default cell offers the creep's faces too
    by_id = {it["id"]: it for it in rec["items"]}
    for p in rec["placements"]:
        it = by_id[p["item"]]
        assert p["face"] in filt.allowed(Item(it["id"], tuple(it["dims"]), it["surfaces"]))
    assert rec["env"]["face_filter"] == "cell-grip-creep"
    assert np.isfinite(rec["utilization"])


def test_a_grip_that_peels_part_way_through_the_turn_is_masked_and_refused_before_the_seal():
    """A 1 x 4 x 2 taped box by its 1 x 2 front face: one row of two cups holds it at the
    grasp and tool down but not part-way through the turn (seen in a physics episode:
    safety factor 0.90 once the cups had sealed, the box pulled off its pose)."""
    from step_sim.cartons import CELL_M, carton_mass, carton_size_m
    from step_sim.control.cups import grasp_candidates
    from step_sim.control.grasp import rot_z
    from step_sim.control.grip_check import (
        candidate_grip,
        carriable,
        carriable_faces,
        place_rotations,
        reorient_rotations,
    )
    from step_sim.sim.conveyor import BOX_YAW
    from step_sim.sim.gripper import SealModel

    dims, surface = (1, 4, 2), 1
    he = carton_size_m(dims, CELL_M) / 2
    mass, eff = carton_mass(dims, CELL_M), SealModel().efficiency(surface)
    R_b = rot_z(BOX_YAW)  # as it stands on the belt
    grips = [candidate_grip("front", np.zeros(3), R_b, he, c, mass, eff)
             for c in grasp_candidates("front", R_b, he)]  # fmt: skip
    at_ends = [g for g in grips if g is not None and carriable(*g)]
    assert at_ends  # the old check, grasp and tool down only, kept the face

    def holds_to(dest) -> bool:
        return any(carriable(g, reorient_rotations(R_b, dest, rots[0])) for g, rots in at_ends)

    (plain, plain_twin), (turned, turned_twin) = place_rotations("front")
    assert holds_to(turned) and not holds_to(turned_twin)  # the turn's direction matters
    assert not holds_to(plain) and not holds_to(plain_twin)  # unrotated: neither holds
    assert "front" not in carriable_faces(he, mass, dict.fromkeys(FACES, eff), FACES)
    assert "top" in carriable_faces(he, mass, dict.fromkeys(FACES, eff), FACES)


def test_the_planner_refuses_the_peeling_grip_before_anything_moves():
    from step_sim.bridge import placement_target
    from step_sim.control.grasp import place_rotation
    from step_sim.control.outcome import Outcome
    from step_sim.control.paths import PlaceTarget

    item = Item(0, (1, 4, 2), dict.fromkeys(FACES, 1))
    env = sim.load("pack_buffer1", 0, items=[item])
    env.reset()
    cell = task_cell(env)
    ex = Executor(cell)
    box = env.task.slots[0]
    size = (np.abs(place_rotation("front")) @ np.array(item.dims, float)).astype(int)
    p = {"face": "front", "rotated": False, "position": [2, 3, 0], "size": size.tolist()}
    target = PlaceTarget(*placement_target(env.task, p, item.dims))
    start = cell.box_pose(box)
    m = ex.execute(box, 0, "front", target, start_level=0)
    assert m.outcome is Outcome.WEAK_GRIP and "along the turn" in m.reason, m.reason
    assert m.total_s < 1e-6 and m.attempts == [Outcome.WEAK_GRIP]  # refused while planning
    p_end, _ = cell.box_pose(box)
    assert np.linalg.norm(p_end - start[0]) < 1e-3  # settling on the belt, not a 40-100 mm drop


def test_the_mask_at_a_scaled_seal_is_the_refusal_of_a_cell_built_with_it():
    """``CellGripFilter(seal_scale=s)`` masks what a cell built with
    ``SealModel.scaled(s)`` refuses, and a weaker seal masks more."""
    from step_sim.sim.gripper import SealModel

    env = sim.load("pack_buffer3", 0, items=ITEMS, seal=SealModel.scaled(0.5))
    env.reset()
    ex = Executor(task_cell(env))
    weak, shipped = CellGripFilter(seal_scale=0.5), CellGripFilter()
    assert weak.name == "cell-grip-seal0.5" and shipped.name == "cell-grip"
    for item in ITEMS:
        box = next(b for b in env.task.slots if env.task.boxes[b].spec.item_id == item.id)
        for face in ("top", "front", "back", "left", "right"):
            assert (face in weak.at_speed(item)) == _executor_holds(ex, box, face), (item, face)
            assert (face in weak.carried(item)) == _executor_holds(ex, box, face, True), face
        assert weak.carried(item) <= shipped.carried(item)
    assert sum(len(weak.carried(it)) for it in ITEMS) < sum(
        len(shipped.carried(it)) for it in ITEMS
    )


def test_a_filter_with_a_seal_scale_out_of_range_is_refused():
    from step_sim.errors import ConfigError

    with pytest.raises(ConfigError, match="seal scale"):
        CellGripFilter(seal_scale=3.0)


def test_a_tall_box_on_one_row_of_cups_is_checked_tilted_as_it_hangs():
    """1 x 5 x 5 taped by its top face: one row of three cups, predicted at safety factor 1.49
    upright, sealed at 0.96 in physics (the box swings about the row); the mask allows for
    the tilt, a two-row grip of a cube is checked upright only."""
    from step_sim.cartons import CELL_M, carton_mass, carton_size_m
    from step_sim.control.cups import grasp_candidates
    from step_sim.control.grasp import rot_z
    from step_sim.control.grip_check import TILT_TOLERANCE_DEG, candidate_grip, carriable, one_row
    from step_sim.control.load import MIN_CARRY_FACTOR, holds
    from step_sim.control.speed import CREEP_A_TOOL, SPEED_LADDER
    from step_sim.sim.conveyor import BOX_YAW
    from step_sim.sim.gripper import SealModel

    R_b, slow = rot_z(BOX_YAW), SPEED_LADDER[-1].a_tool

    def grips(dims, surface):
        he = carton_size_m(dims, CELL_M) / 2
        m, eff = carton_mass(dims, CELL_M), SealModel().efficiency(surface)
        out = (candidate_grip("top", np.zeros(3), R_b, he, c, m, eff)
               for c in grasp_candidates("top", R_b, he))  # fmt: skip
        return [g for g in out if g is not None]

    tall = grips((1, 5, 5), 1)
    assert all(one_row(g) for g, _ in tall) and TILT_TOLERANCE_DEG > 0
    assert any(holds(g, rots, slow, MIN_CARRY_FACTOR) >= 0 for g, rots in tall)  # upright
    assert not any(carriable(g, rots, slow) for g, rots in tall)  # tilted as it hangs: no
    item = Item(9, (1, 5, 5), {"top": 1, "front": 1, "back": 2, "left": 1, "right": 1})
    assert CellGripFilter().at_speed(item) == frozenset({"left", "right"})
    # a creep carries it tilted too (slower than the bottom rung: the mask offers the side
    # faces at ladder speed and keeps the creep for a box with none)
    assert any(carriable(g, rots, CREEP_A_TOOL) for g, rots in tall)
    assert CellGripFilter(creep=True).allowed(item) == frozenset({"left", "right"})
    assert CellGripFilter(creep=True).allowed(item, frozenset({"top"})) == frozenset({"top"})
    cube = grips((3, 3, 3), 1)
    assert any(not one_row(g) and carriable(g, rots, slow) for g, rots in cube)


def test_an_item_offered_only_at_a_creep_is_a_last_resort_and_creep_can_be_switched_off():
    cube = Item(1, (5, 5, 5), dict.fromkeys(FACES, 1))  # 12.4 kg, taped: no face at speed
    small = Item(2, (2, 2, 2), dict.fromkeys(FACES, 1))
    filt, off = CellGripFilter(creep=True), CellGripFilter()
    assert filt.last_resort(cube) and not filt.last_resort(small)
    assert filt.allowed(cube) == frozenset({"top"}) and off.allowed(cube) == frozenset()
    assert not off.last_resort(cube) and off.allowed(small) == filt.allowed(small)
    assert off.name == "cell-grip" and filt.name == "cell-grip-creep"

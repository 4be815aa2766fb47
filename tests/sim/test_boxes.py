"""Box sizes, masses, face frames and the conveyor/bin helpers."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim import sim
from step_sim.errors import ConfigError, UnknownNameError
from step_sim.sim.boxes import (
    CARTON_DENSITY,
    CLEARANCE_M,
    FACE_NORMALS,
    FACES,
    BoxSpec,
    face_from_normal,
)
from step_sim.sim.kinematics import PAYLOAD_KG


def test_size_mass_and_payload() -> None:
    spec = BoxSpec(3, (1, 2, 5), dict.fromkeys(FACES, 0))
    np.testing.assert_allclose(spec.size_m, [0.076, 0.156, 0.396])
    assert spec.mass == pytest.approx(0.076 * 0.156 * 0.396 * CARTON_DENSITY)
    biggest = BoxSpec(0, (5, 5, 5))
    assert 0.08 * 5 - CLEARANCE_M == pytest.approx(0.396)  # 8-40 cm boxes
    assert biggest.mass <= PAYLOAD_KG


def test_spec_validation() -> None:
    with pytest.raises(ConfigError):
        BoxSpec(0, (0, 1, 1))
    with pytest.raises(UnknownNameError, match="front"):
        BoxSpec(0, (1, 1, 1), {"bottom": 1})
    with pytest.raises(ConfigError):
        BoxSpec(0, (1, 1, 1), {"top": 3})
    assert BoxSpec(0, (1, 1, 1), {"top": 2}).category("top") == 2


@pytest.mark.parametrize("face", list(FACE_NORMALS))
def test_face_from_normal_roundtrip(face: str) -> None:
    noisy = FACE_NORMALS[face] + np.array([0.1, -0.05, 0.08])
    assert face_from_normal(noisy / np.linalg.norm(noisy)) == face


def test_face_poses_on_the_conveyor_front_faces_robot() -> None:
    spec = BoxSpec(0, (3, 2, 1), dict(top=0, front=1, back=2, left=0, right=1))
    env = sim.load("pack_buffer1", specs=[spec])
    env.reset()
    task, physics = env.task, env.physics
    box = task.boxes[0]
    centre, _ = box.get_pose(physics)
    for face in FACES:
        p, n = box.face_pose(physics, face)
        assert np.linalg.norm(n) == pytest.approx(1.0)
        assert (p - centre) @ n > 0  # on the outside, along the normal
    _, n_front = box.face_pose(physics, "front")
    to_robot = -centre[:2] / np.linalg.norm(centre[:2])
    assert (
        n_front[:2] @ np.array([1.0, 0.0]) > 0.99
    )  # front (-y item) faces world +x: the robot side
    assert to_robot[0] > 0
    _, n_top = box.face_pose(physics, "top")
    np.testing.assert_allclose(n_top, [0, 0, 1], atol=1e-3)
    # l (3 cells) runs along the belt (world y)
    p_left, _ = box.face_pose(physics, "left")
    p_right, _ = box.face_pose(physics, "right")
    assert abs((p_right - p_left)[1]) == pytest.approx(spec.size_m[0], abs=1e-3)


def test_bin_helpers() -> None:
    env = sim.load("pack_buffer1", specs=[BoxSpec(0, (1, 1, 1))])
    b = env.task.bin
    assert b.grid == (10, 10, 10)
    # the grid stands centred on the bin floor: 60 mm from the front and back walls,
    # 160 mm from the side walls
    lay = sim.DEFAULT_LAYOUT
    np.testing.assert_allclose(
        b.cell_to_world(0, 0, 0) - np.array(lay.bin_origin), [0.06, 0.16, 0.0], atol=1e-12
    )
    far = np.array(lay.bin_origin) + lay.bin_inner - b.cell_to_world(10, 10, 10)
    np.testing.assert_allclose(far, [0.06, 0.16, 0.0], atol=1e-12)
    assert lay.wall_gaps == pytest.approx((0.06, 0.06, 0.16, 0.16))
    np.testing.assert_allclose(b.placement_center((1, 2, 3), (2, 2, 2)), b.cell_to_world(2, 3, 4))
    with pytest.raises(ConfigError):
        b.placement_center((10, 0, 0), (2, 1, 1))


def test_layout_refuses_a_grid_that_does_not_fit() -> None:
    from step_sim.sim.layout import CellLayout

    with pytest.raises(ConfigError, match="does not fit the bin"):
        CellLayout(grid=(12, 10, 10))


def test_queue_advances_in_stream_order() -> None:
    specs = [BoxSpec(i, (2, 2, 2)) for i in range(5)]
    env = sim.load("pack_buffer3", specs=specs)
    env.reset()
    task, physics = env.task, env.physics
    assert task.slots == [0, 1, 2]
    task.park_box(physics, 1)  # "picked" from slot 1
    assert task.advance(physics, 1) == [0, 2, 3]
    task.step(physics, 600)  # the belt carries the shifted boxes onto their stops
    for slot, i in enumerate(task.slots):
        pos, _ = task.boxes[i].get_pose(physics)
        rest = task.conveyor.rest_position(slot, sim.conveyor.size_in_world(specs[i].size_m))
        assert np.linalg.norm(pos - rest) < 0.005
    task.park_box(physics, 0)
    task.advance(physics, 0)
    task.park_box(physics, 2)
    assert task.advance(physics, 0) == [3, 4, None]  # stream exhausted
    with pytest.raises(ConfigError):
        task.advance(physics, 3)


def test_seal_model_validation_and_items_from_the_packing_core() -> None:
    from step_sim.sim.gripper import SealModel

    with pytest.raises(ConfigError, match="labeled"):
        SealModel(labeled=1.5)
    assert SealModel().efficiency(0) > SealModel().efficiency(1) > SealModel().efficiency(2)
    packing = pytest.importorskip("step_sim.packing")
    item = packing.make_item(7, (2, 3, 4), {"top": 1, "front": 2, "back": 0, "left": 0, "right": 1})
    spec = BoxSpec.from_item(item)
    assert spec.item_id == 7 and spec.dims == (2, 3, 4) and spec.category("front") == 2


def test_a_resurfaced_box_matches_one_built_with_those_surfaces() -> None:
    from step_sim.sim.boxes import FACES, BoxSpec

    mixed = {"top": 1, "front": 2, "back": 0, "left": 2, "right": 1}
    built = sim.load("pack_buffer1", specs=[BoxSpec(0, (2, 3, 4), mixed)])
    built.reset()
    env = sim.load("pack_buffer1", specs=[BoxSpec(0, (2, 3, 4), dict.fromkeys(FACES, 0))])
    env.reset()
    before = env.physics.model.tex_data.copy()
    env.task.resurface(env.physics, 0, mixed)
    env.reset()
    assert env.task.boxes[0].spec.surfaces == mixed
    assert not np.array_equal(before, env.physics.model.tex_data)
    np.testing.assert_array_equal(env.physics.model.tex_data, built.physics.model.tex_data)
    grip, want = env.task.gripper, built.task.gripper
    np.testing.assert_array_equal(grip._box_eff_pad, want._box_eff_pad)
    with pytest.raises(ConfigError, match="out of range"):
        env.task.resurface(env.physics, 1, mixed)

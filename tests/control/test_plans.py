"""Kinematic plans on the full cell (no stepping): the swing about the base keeps axis 1
in its range, and the staging regrasp of a left face plans."""

from dataclasses import replace

import numpy as np
import pytest

from step_sim import sim
from step_sim.bridge import placement_target
from step_sim.control.executor import Executor, PlaceTarget
from step_sim.control.paths import arc, swing_angle
from step_sim.control.physics_cell import task_cell
from step_sim.packing import Item, placed_size

BASE = np.zeros(3)


def test_swing_never_crosses_behind_the_base():
    # just downstream of the middle slot (azimuth -176 deg) to the bin's far side (+24 deg):
    # the shorter way round (-160 deg) would pass straight behind the robot, where axis 1
    # (range -180..+180 deg) cannot follow
    a, b = np.array([-0.8, -0.06, 0.9]), np.array([0.9, 0.4, 0.9])
    assert swing_angle(BASE, a, b) == pytest.approx(np.arctan2(0.4, 0.9) - np.arctan2(-0.06, -0.8))
    assert swing_angle(BASE, a, b) > np.pi  # the long way, through the front
    az = [np.arctan2(p[1], p[0]) for p, _ in arc(BASE, a, np.eye(3), b, np.eye(3))]
    assert np.all(np.diff(az) > 0), az  # monotone: no jump through +-180 deg


def _cell3():
    items = [
        Item(i, d, dict.fromkeys(sim.FACES, 0)) for i, d in enumerate([(2, 2, 2)] * 2 + [(1, 5, 4)])
    ]
    env = sim.load("pack_buffer3", 0, items=items)
    env.reset()
    return env, task_cell(env)


@pytest.fixture(scope="module")
def cell3():
    return _cell3()


def _target(env, dims, face, position):
    size = list(placed_size(dims, face, False))
    p = {"face": face, "rotated": False, "position": list(position), "size": size}
    return PlaceTarget(*placement_target(env.task, p, dims))


def test_top_pick_from_middle_slot_plans_to_the_far_side_of_the_bin(cell3):
    env, cell = cell3
    ex = Executor(cell)
    box = env.task.slots[1]  # 2x2x2 against the middle stop: centre y = -0.15 m (az -169 deg)
    ex.planner.start(box)
    dest = ex.planner.twin(box, _target(env, (2, 2, 2), "top", (2, 8, 0)))  # world y = +0.32 m
    assert ex.planner.plan(box, "top", dest, cell.arm_q()) is not None, ex.plan_failure


def test_left_face_against_the_stop_is_regrasped_through_staging(cell3):
    # the left face of a box on the belt rests against its slot's stop, with the
    # downstream box in the way of the gripper: no direct grasp, but the staging detour
    # (pick by the top, set down turned, pick by the left face) plans
    env, cell = cell3
    ex = Executor(cell)
    box = env.task.slots[2]
    ex.planner.start(box)
    final = ex.planner.twin(box, _target(env, (1, 5, 4), "left", (4, 0, 0)))
    assert ex.planner.plan(box, "left", final, cell.arm_q()) is None
    staged = ex.staging.plan(box, "left", final)
    assert staged is not None, ex.plan_failure
    # the set-down is the turn whose follow-up pick was checked, never its 180 deg twin
    # (that turned the left face away from the robot: "IK 56-93 mm off even after staging")
    plan, dest = staged
    np.testing.assert_allclose(plan.dest.R, dest.R)
    left = dest.R @ np.array([-1.0, 0.0, 0.0])
    assert left[:2] @ -(dest.pos[:2] / np.linalg.norm(dest.pos[:2])) > 0.5  # toward the base


def test_shifted_grasp_places_a_narrow_box_against_the_left_wall():
    # a 1 x 1 x 3 cell box (76 mm square top) against wall_left: no cup lip fits the face
    # with the plate centred (cups 40 mm off the centre, the limit 22 mm), so only grasps
    # shifted by a cup pitch or flush with an edge hold it; the flush ones keep the
    # 210 x 130 mm plate off the wall on the way down
    from step_sim.control.cups import grasp_candidates

    from .test_executor import run_action

    he = (np.array([1, 1, 3]) * 0.08 - 0.004) / 2
    assert all(c.cups == 0 for c in grasp_candidates("top", np.eye(3), he) if c.shift == (0, 0))
    m, ex, _ = run_action((1, 1, 3), "top", 0, level=2, position=(4, 0, 0))
    assert m.status == "placed", (m, ex.failures)
    assert m.retries == 0 and m.settle_mm < 20.0 and m.tilt_deg < 5.0


def test_a_pick_from_the_staging_table_lifts_above_the_bin_rim_before_it_swings(cell3):
    # the table stands 0.4 m from the bin's near corner: a box picked there by its top
    # climbed over the first part of the swing and scraped wall_left's top edge
    env, cell = cell3
    ex = Executor(cell)
    box = env.task.slots[0]  # a 2 x 2 x 2 box
    he = cell.box_half_extents(box)
    ex.planner.box, ex.planner.he = box, he
    dest = _target(env, (2, 2, 2), "top", (0, 0, 0))
    rel = (np.array([0.0, 0.0, he[2]]), np.diag([1.0, -1.0, -1.0]))
    centre, _ = cell.staging_pose()
    on_table = np.asarray(centre, float) + [0.0, 0.0, he[2]]
    wps, labels = ex.planner.loaded_poses(on_table, np.eye(3), rel, dest, "top", 1.0)
    lift_end = wps[labels.index("lift")][-1][0]  # tool position at the top of the lift
    box_bottom = lift_end[2] - rel[0][2] - he[2]
    assert box_bottom >= dest.clear_z + ex.cfg.clearance_m - 1e-6
    # from the belt, far from the bin, the lift only clears the belt neighbours
    p_belt, R_belt = cell.box_pose(box)
    wps, labels = ex.planner.loaded_poses(p_belt, R_belt, rel, dest, "top", 1.0)
    lift_end = wps[labels.index("lift")][-1][0]
    assert lift_end[2] - rel[0][2] - he[2] < dest.clear_z + ex.cfg.clearance_m


def test_the_lift_clears_a_box_waiting_on_the_staging_table(cell3):
    # the swing from the belt passes over the staging table: a box picked on the belt
    # hit a tall box left on the table and tore off the cups
    env, cell = cell3
    ex = Executor(cell)
    box, other = env.task.slots[0], env.task.slots[2]  # a 2 x 2 x 2 box, the 1 x 5 x 4 one
    he = cell.box_half_extents(box)
    ex.planner.box, ex.planner.he = box, he
    dest = _target(env, (2, 2, 2), "top", (0, 0, 0))
    rel = (np.array([0.0, 0.0, he[2]]), np.diag([1.0, -1.0, -1.0]))
    p_belt, R_belt = cell.box_pose(box)
    saved = cell.box_pose(other)[0].copy()
    centre, _ = cell.staging_pose()
    he_o = cell.box_half_extents(other)
    env.task.teleport_box(env.physics, other, np.asarray(centre) + [0.0, 0.0, he_o[2] + 0.001])
    env.physics.forward()
    try:
        wps, labels = ex.planner.loaded_poses(p_belt, R_belt, rel, dest, "top", 1.0)
        lift_end = wps[labels.index("lift")][-1][0]
        table_box_top = cell.box_pose(other)[0][2] + he_o[2]
        assert lift_end[2] - rel[0][2] - he[2] >= table_box_top + ex.cfg.clearance_m - 1e-6
    finally:
        env.task.teleport_box(env.physics, other, saved)
        env.physics.forward()


def test_the_planner_says_whether_a_failed_plan_failed_on_the_grasp_or_the_carry():
    # what the closed loop moves the target for (Executor.target_failed) rather than mask
    # the face: a carry that fails after the grasp planned (a cell of its own: the arm at
    # home, as the other tests' plans leave it elsewhere)
    env, cell = _cell3()
    ex = Executor(cell)
    box = env.task.slots[1]
    ex.planner.start(box)
    ex.planner.reset_failure()
    near = ex.planner.twin(box, _target(env, (2, 2, 2), "top", (2, 8, 0)))
    far = replace(near, pos=near.pos + np.array([2.5, 0.0, 0.0]))  # 2.5 m past the bin
    assert ex.planner.plan(box, "top", far, cell.arm_q()) is None
    assert ex.planner.grasp_planned and ex.plan_failure.startswith("carry")
    # the left face against its slot's stop: no grasp plans, whatever the target
    box = env.task.slots[2]
    ex.planner.start(box)
    ex.planner.reset_failure()
    final = ex.planner.twin(box, _target(env, (1, 5, 4), "left", (4, 0, 0)))
    assert ex.planner.plan(box, "left", final, cell.arm_q()) is None
    assert not ex.planner.grasp_planned

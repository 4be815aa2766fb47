"""Physics tests of the executor on the sim layer's cell (pack_buffer1: one box)."""

import numpy as np
import pytest

from step_sim import sim
from step_sim.bridge import placement_target
from step_sim.bridge.pose import slide_direction
from step_sim.control.executor import Executor, ExecutorConfig, PlaceTarget
from step_sim.control.grasp import place_rotation
from step_sim.control.outcome import Outcome
from step_sim.control.physics_cell import task_cell

# pinned seal model so these tests do not move when the cell's default is re-tuned
SEAL = sim.SealModel(smooth=1.0, taped=0.35, labeled=0.2)


def run_action(dims, face, category, level, position=(2, 3, 0), config=None, slide=False):
    """One action into an empty bin; ``slide``: come down off the walls the target ends
    against, as the join does (``bridge.pose.slide_direction``)."""
    spec = sim.BoxSpec(0, dims, dict.fromkeys(sim.FACES, category))
    env = sim.load("pack_buffer1", 0, specs=[spec], seal=SEAL)
    env.reset()
    cell = task_cell(env)
    size = (np.abs(place_rotation(face)) @ np.array(dims, float)).astype(int).tolist()
    p = {"face": face, "rotated": False, "position": list(position), "size": size}
    centre, R, wall = placement_target(env.task, p, dims)
    ex = Executor(cell, config)
    side = slide_direction(np.zeros((10, 10), int), position, size) if slide else (0.0, 0.0)
    m = ex.execute(0, 7, face, PlaceTarget(centre, R, wall, side), start_level=level)
    return m, ex, cell


def test_smooth_box_at_slow_level_transfers_without_failure():
    m, ex, cell = run_action((3, 2, 2), "top", 0, level=3)
    assert m.status == "placed", (m, ex.failures)
    assert m.retries == 0 and m.retry_s == 0.0
    assert m.settle_mm < 20.0 and m.tilt_deg < 5.0
    assert 0 < m.transport_s < m.total_s
    assert m.reorient_s == 0.0
    rec = m.to_record()
    assert rec["item"] == 7 and rec["status"] == "placed"
    # the retreat lifts the cups clear of the bin rim (a free move to the next pick that
    # starts below it drags the gripper along the wall)
    wall_top = sim.DEFAULT_LAYOUT.bin_origin[2] + sim.DEFAULT_LAYOUT.bin_inner[2]
    assert cell.tool_pose()[0][2] >= wall_top + ex.cfg.retreat_clear_m - 0.01


def test_without_the_retreat_the_action_measures_the_same_and_the_arm_stays():
    # a calibration trial skips the untimed retreat: same measurement, cups left at the
    # released box (below the rim, where the retreat would have lifted them)
    a, _, _ = run_action((3, 2, 2), "top", 0, level=3)
    b, ex, cell = run_action((3, 2, 2), "top", 0, level=3, config=ExecutorConfig(retreat=False))
    assert b.status == "placed", ex.failures
    # the settled pose is read with the cups resting on the face instead of lifted off
    timed = {k: v for k, v in a.to_record().items() if k not in ("settle_mm", "tilt_deg")}
    assert {k: b.to_record()[k] for k in timed} == timed
    assert abs(b.settle_mm - a.settle_mm) < 5.0
    wall_top = sim.DEFAULT_LAYOUT.bin_origin[2] + sim.DEFAULT_LAYOUT.bin_inner[2]
    assert cell.tool_pose()[0][2] < wall_top


def _one_box_cell():
    """A smooth 3 x 2 x 2 box on the belt of a fresh cell, and the target (centre, rotation,
    wall top) of its top-face placement at cell (2, 3, 0)."""
    spec = sim.BoxSpec(0, (3, 2, 2), dict.fromkeys(sim.FACES, 0))
    env = sim.load("pack_buffer1", 0, specs=[spec], seal=SEAL)
    env.reset()
    p = {"face": "top", "rotated": False, "position": [2, 3, 0], "size": [3, 2, 2]}
    return env, task_cell(env), placement_target(env.task, p, (3, 2, 2))


def test_the_move_home_lifts_the_arm_out_of_the_bin_to_its_posture():
    # the arm left at a released box below the rim (no retreat): the move the executor
    # makes when no approach plans from there brings it home without moving the box
    env, cell, (centre, R, wall) = _one_box_cell()
    ex = Executor(cell, ExecutorConfig(retreat=False))
    m = ex.execute(0, 7, "top", PlaceTarget(centre, R, wall, (0.0, 0.0)), start_level=3)
    assert m.status == "placed", ex.failures
    assert cell.tool_pose()[0][2] < wall
    box_before = cell.box_pose(0)[0].copy()
    wall_top = sim.DEFAULT_LAYOUT.bin_origin[2] + sim.DEFAULT_LAYOUT.bin_inner[2]
    assert ex.after.go_home(wall_top)
    assert np.abs(cell.arm_q() - np.asarray(cell.ik.posture)).max() < 0.02
    assert np.linalg.norm(cell.box_pose(0)[0] - box_before) < 0.005


def test_measured_time_decreases_with_speed_level_without_failures():
    times, slowed = [], []
    for level in (4, 2, 0):
        m, ex, _ = run_action((2, 2, 2), "top", 0, level=level)
        assert m.status == "placed" and m.retries == 0, (level, ex.failures)
        times.append(m.total_s)
        slowed.append(m.slowed)
    assert times[0] > times[1] and times[0] > times[2], times
    # the fastest level is faster still, unless the slip onset brought the override down
    # (the box creeps 15 mm in the cups at 30 m/s^2; then it costs a few tenths of a second)
    assert times[1] > times[2] or slowed[2], (times, slowed)


@pytest.mark.slow
def test_weak_seal_fails_at_fastest_level_and_retry_succeeds():
    # 5x4x3 cells, labelled top: torn off at 30 and 15 m/s^2, placed on a later re-pick
    # (measured; with the lip contact at its own stiffness the taped top of the same box
    # holds at 30 m/s^2). (A former 4x4x4 labeled case only came through on its 4th
    # re-pick, from where the box had fallen; that outcome flipped with 1e-16 rad changes
    # of the swing path.)
    m, ex, _ = run_action(
        (5, 4, 3),
        "top",
        2,
        level=0,
        position=(3, 4, 0),
        config=ExecutorConfig(retry_limit=4, load_speed=False),  # retries, not load choice
    )
    assert m.retries >= 1, m
    assert any("suction lost" in f for f in ex.failures), ex.failures
    assert m.status.startswith("placed"), (m, ex.failures)
    assert m.retry_s > 0 and m.total_s > m.transport_s + m.retry_s - 1e-6


@pytest.mark.slow
def test_side_face_is_reoriented_face_up():
    m, ex, cell = run_action((3, 2, 3), "front", 0, level=2)
    assert m.status.startswith("placed"), (m, ex.failures)
    assert m.reorient_s > 0
    _, R = cell.box_pose(0)
    # the grasped face (front, item -y) now points up
    assert (R @ np.array([0, -1.0, 0]))[2] > 0.95


def test_a_grip_too_weak_for_the_slowest_level_is_not_lifted():
    # 1 x 5 x 5 cells, labeled top (seal 0.2 here): one row of three cups fits the 76 mm
    # wide face, the box's centre 0.19 m below them; the load model gives S = 0.4 at the
    # slowest level
    from step_sim.control.outcome import Outcome

    m, ex, cell = run_action((1, 5, 5), "top", 2, level=0)
    assert m.outcome is Outcome.WEAK_GRIP, (m, ex.failures)
    assert m.outcome.planning and not m.released
    assert "safety factor" in m.reason
    # nothing was carried: no suction loss, no staging detour
    assert m.attempts == [Outcome.WEAK_GRIP]
    assert m.total_s < 1.0


def test_the_same_box_by_its_large_face_is_carried():
    m, ex, cell = run_action((1, 5, 5), "left", 0, level=0)
    assert m.status == "placed", (m, ex.failures)


def test_a_light_box_on_a_narrow_face_stays_sealed_through_the_carry():
    # a 0.18 kg box by its 76 x 156 mm right face: the plate flush with two face edges
    # put two cups 9 mm inside their seal limit; the box crept 7 mm in the cups during
    # the lift, both leaked and it fell ("0 cups in contact"). Planned with the cup
    # margin, a cup row is centred on the narrow axis
    m, ex, _ = run_action((1, 2, 1), "right", 0, level=0, position=(8, 7, 0))
    assert m.status == "placed", (m, ex.failures)
    assert m.retries == 0 and m.settle_mm < 20.0


def test_a_box_for_a_corner_comes_down_off_the_walls():
    # 3 x 4 x 1 cells against two walls (2 mm of clearance each; here the grid's edges
    # count as walls, as for a bin without the centred grid's margins): straight down, a
    # few mm of creep caught its bottom edge on a wall top and tore it off the cups; it
    # now comes down 12 mm off both walls and moves across last
    m, ex, _ = run_action((3, 4, 1), "top", 0, level=0, position=(7, 0, 0), slide=True)
    assert m.status == "placed", (m, ex.failures)
    assert m.retries == 0 and m.settle_mm < 20.0 and m.tilt_deg < 5.0


@pytest.mark.parametrize("gentle", [True, pytest.param(False, marks=pytest.mark.slow)])
def test_a_slab_on_the_staging_table_is_grasped_without_being_pushed_off(gentle, monkeypatch):
    # a free-standing 2 x 1 x 4 slab (76 mm thick, 316 mm tall) picked by its broad front
    # face: at the unloaded level-0 speed the cups pushed it 14 and 29 mm off (past the
    # vacuum's 4 mm reach: no seal) before a grasp held; the gentle last move does not
    import dataclasses

    import step_sim.control.motion as motion

    spec = sim.BoxSpec(0, (2, 1, 4), dict.fromkeys(sim.FACES, 0))
    env = sim.load("pack_buffer1", 0, specs=[spec], seal=SEAL)
    env.reset()
    cell = task_cell(env)
    centre, _ = cell.staging_pose()
    he = cell.box_half_extents(0)
    env.task.teleport_box(env.physics, 0, np.asarray(centre) + [0.0, 0.0, he[2] + 0.001])
    for _ in range(50):
        env.physics.step()
    p = {"face": "front", "rotated": False, "position": [3, 3, 0], "size": [2, 4, 1]}
    target = PlaceTarget(*placement_target(env.task, p, (2, 1, 4)))
    cfg = dataclasses.replace(ExecutorConfig(), grasp_v_m_s=0.25 if gentle else None)
    ex = Executor(cell, cfg)
    pushed = []
    run = motion.Mover.run

    def timed_run(self, traj, *a, **k):
        p0 = self.cell.box_pose(0)[0]
        out = run(self, traj, *a, **k)
        if "grasp" in traj.labels:
            pushed.append(float(np.linalg.norm(self.cell.box_pose(0)[0][:2] - p0[:2])))
        return out

    monkeypatch.setattr(motion.Mover, "run", timed_run)
    m = ex.execute(0, 7, "front", target)
    if gentle:
        assert m.status == "placed" and ex.failures == [], (m, ex.failures)
        assert max(pushed) < 0.003
    else:  # the contrast that makes the test mean something
        assert "no cup sealed on the face" in ex.failures and max(pushed) > 0.004


def _displace_first_release(ex, cell, env, shift_m):
    """Make the first release settle ``shift_m`` (world x) off its target, flat on the
    floor: as if it had slid there; later releases settle where physics puts them."""
    settle = ex.after.settle
    calls = []

    def displaced(box, dest):
        if not calls:
            p, _ = cell.box_pose(box)
            env.task.teleport_box(env.physics, box, p + np.array([shift_m, 0.0, 0.0]))
        calls.append(box)
        return settle(box, dest)

    ex.after.settle = displaced
    return calls


@pytest.mark.parametrize("limit", [1, 0])
def test_a_box_released_off_target_in_the_bin_is_picked_again(limit):
    env, cell, (centre, R, wall) = _one_box_cell()
    ex = Executor(cell, ExecutorConfig(recover_limit=limit))
    releases = _displace_first_release(ex, cell, env, 0.16)
    m = ex.execute(0, 7, "top", PlaceTarget(centre, R, wall, (0.0, 0.0)), start_level=3)
    if limit == 0:  # the release's outcome stands
        assert m.outcome is Outcome.OFF_TARGET and m.retries == 0, (m, ex.failures)
        assert len(releases) == 1 and m.settle_mm > 150
        return
    # picked from where it lay, one level slower, and set down on its target
    assert m.outcome is Outcome.PLACED, (m, ex.failures)
    assert m.attempts == [Outcome.OFF_TARGET] and m.retries == 1
    assert len(releases) == 2 and m.settle_mm < 20.0
    assert m.level == 4 and 0 < m.retry_s < m.total_s
    assert ex.failures[0].startswith("re-pick: off target by")

"""Speed from the load (control/load.py): the lever-rule seal check and the level choice."""

import numpy as np
import pytest

from step_sim.control.load import Grip, choose_level, margin
from step_sim.control.speed import SPEED_LADDER
from step_sim.errors import ConfigError

CUPS = np.array([[x, y] for y in (-0.04, 0.04) for x in (-0.07, 0.0, 0.07)])
DOWN = np.diag([1.0, -1.0, -1.0])  # tool z straight down
SIDE = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])  # tool z along +x


def lift_limit(grip, R=DOWN):
    """Vertical lift acceleration at which the grip lets go (safety factor 1)."""
    lo, hi = 0.0, 200.0
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if margin(grip, R, np.array([0, 0, mid]), 1.0)[0] >= 0 else (lo, mid)
    return lo


def test_vertical_lift_limit_is_force_over_mass_minus_g():
    # 5x5x5 cells, 12.4 kg, labelled top (a third of 75.4 N per cup): the suction rig
    # measured 2.4 m/s^2 (sim/gripper.py table); the centred pull alone gives the same
    grip = Grip(12.4, np.array([0, 0, 0.198]), CUPS, np.full(6, 75.4 * 0.33))
    assert lift_limit(grip) == pytest.approx(6 * 75.4 * 0.33 / 12.4 - 9.81, abs=0.05)


def test_off_centre_grip_peels_before_a_centred_one():
    centred = Grip(6.0, np.array([0.0, 0, 0.15]), CUPS, np.full(6, 75.4))
    offset = Grip(6.0, np.array([0.10, 0, 0.15]), CUPS, np.full(6, 75.4))
    assert lift_limit(offset) < 0.8 * lift_limit(centred)


def test_side_grip_is_weaker_than_top_grip():
    grip = Grip(6.3, np.array([0, 0, 0.158]), CUPS, np.full(6, 75.4))
    top = choose_level(grip, [DOWN])
    side = choose_level(grip, [SIDE])
    assert side.static_factor < top.static_factor
    assert side.level.index >= top.level.index


def test_heavier_and_leakier_boxes_get_slower_levels():
    def level(mass, eff, n=6):
        grip = Grip(mass, np.array([0, 0, 0.1]), CUPS[:n], np.full(n, 75.4 * eff))
        return choose_level(grip, [DOWN]).level.index

    assert level(1.0, 1.0) == 0
    assert level(1.0, 1.0) <= level(6.0, 1.0) <= level(6.0, 0.45)
    assert level(6.0, 1.0, n=6) <= level(6.0, 1.0, n=2)
    assert level(6.0, 1.0) < level(6.0, 0.45)


def test_chosen_level_meets_the_factor_and_the_start_is_a_floor():
    grip = Grip(2.6, np.array([0, 0, 0.118]), CUPS, np.full(6, 75.4))
    c = choose_level(grip, [DOWN], factor=2.0)
    assert c.factor >= 2.0 - 1e-3
    assert choose_level(grip, [DOWN], start=3).level.index >= 3
    with pytest.raises(ConfigError, match="0..5"):
        choose_level(grip, [DOWN], start=7)


def test_no_level_meets_an_impossible_load_and_says_so():
    grip = Grip(12.4, np.array([0, 0, 0.198]), CUPS[:2], np.full(2, 75.4 * 0.33))
    c = choose_level(grip, [DOWN])
    assert c.level.index == len(SPEED_LADDER) - 1 and c.factor < 1.0 and c.static_factor < 1.0
    assert margin(Grip(1.0, np.zeros(3), CUPS[:0], np.zeros(0)), DOWN, np.zeros(3), 2)[0] < 0


def test_side_face_grasp_is_ranked_by_its_peel():
    # a 4 x 4 x 4 cell box (6.3 kg) held by a vertical face: with the plate's long axis
    # (cup pitch 70 mm, three cups) vertical the peel moment of the box hanging 158 mm off
    # the face spreads over a longer lever than with the 80 mm pitch rows vertical, so the
    # executor tries that turn first
    from step_sim.control.executor import Executor
    from step_sim.control.grasp import grasp_pose

    class MassOnly:
        def box_mass(self, box):
            return 6.3

    ex = Executor(MassOnly())
    ex.planner.box = 0
    he = (np.array((4, 4, 4)) * 0.08 - 0.004) / 2
    R_b = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    flip, across, shift, _ = next(ex.planner.grasp_variants("front", np.zeros(3), R_b, he))
    _, g_R = grasp_pose("front", np.zeros(3), R_b, he, flip, across, shift)
    assert abs(g_R[2, 0]) == pytest.approx(1.0)  # plate x (70 mm pitch) vertical


def test_continuous_choice_sits_between_rungs_at_the_factor():
    grip = Grip(6.3, np.array([0, 0, 0.158]), CUPS, np.full(6, 75.4))
    rung = choose_level(grip, [DOWN], continuous=False)
    fine = choose_level(grip, [DOWN])
    assert fine.level.index == rung.level.index > 0
    faster = SPEED_LADDER[rung.level.index - 1]
    assert rung.level.a_tool <= fine.level.a_tool < faster.a_tool
    assert fine.factor == pytest.approx(2.0, abs=0.05)  # as fast as the factor allows


def test_the_bottom_rung_carries_a_heavy_box_held_far_above_its_centre():
    # 5x5x4 cells, 9.9 kg, taped top (45 % seal): below factor 1 at 1.9 m/s^2 (the peel
    # of a sideways acceleration 158 mm below the plate), carried at the 0.95 m/s^2 rung
    from step_sim.control.load import MIN_CARRY_FACTOR, holds

    grip = Grip(9.9, np.array([0, 0, 0.158]), CUPS, np.full(6, 75.4 * 0.45))
    assert SPEED_LADDER[-1].a_tool < SPEED_LADDER[-2].a_tool
    assert holds(grip, [DOWN], SPEED_LADDER[-2].a_tool, MIN_CARRY_FACTOR) < 0
    assert holds(grip, [DOWN], SPEED_LADDER[-1].a_tool, MIN_CARRY_FACTOR) >= 0
    c = choose_level(grip, [DOWN])
    assert c.level.index == len(SPEED_LADDER) - 1 and MIN_CARRY_FACTOR <= c.factor < 2.0


def test_the_reserve_rung_is_not_used_to_reach_the_design_factor():
    # 6 kg on the same grip: factor 1.58 at 1.9 m/s^2, 2 only below it; it runs at the
    # rung above the reserve, as a heavier box that misses 2 everywhere does
    light, heavy = (
        Grip(m, np.array([0, 0, 0.158]), CUPS, np.full(6, 75.4 * 0.45)) for m in (6.0, 7.0)
    )
    assert (
        choose_level(light, [DOWN]).level == choose_level(heavy, [DOWN]).level == SPEED_LADDER[-2]
    )
    # a retry that starts at the reserve stays there
    assert choose_level(light, [DOWN], start=len(SPEED_LADDER) - 1).level == SPEED_LADDER[-1]


def test_a_grip_below_factor_1_at_the_bottom_rung_creeps_at_the_fastest_that_holds():
    # 5x5x5 cells, 12.4 kg, taped top on six cups: factor 0.96 at 0.95 m/s^2, 1.67 at rest
    from step_sim.control.load import MIN_CARRY_FACTOR, holds, reached_factor
    from step_sim.control.speed import CREEP_A_TOOL

    grip = Grip(12.4, np.array([0, 0, 0.198]), CUPS, np.full(6, 75.4 * 0.45))
    bottom = SPEED_LADDER[-1]
    assert holds(grip, [DOWN], bottom.a_tool, MIN_CARRY_FACTOR) < 0
    c = choose_level(grip, [DOWN])
    assert c.level.index == bottom.index and CREEP_A_TOOL <= c.level.a_tool < bottom.a_tool
    assert 0 < c.level.v_tool < bottom.v_tool and 0 < c.level.joint_scale < bottom.joint_scale
    assert MIN_CARRY_FACTOR <= c.factor < MIN_CARRY_FACTOR * 1.02  # the fastest that holds
    assert reached_factor(grip, [DOWN], c.level.a_tool * 1.1) < MIN_CARRY_FACTOR
    # a retry at the bottom rung creeps as well; a grip too weak even at the floor does not
    assert choose_level(grip, [DOWN], start=bottom.index).level == c.level
    weak = Grip(12.4, np.array([0, 0, 0.198]), CUPS[:2], np.full(2, 75.4 * 0.33))
    assert choose_level(weak, [DOWN]).level == bottom


def test_a_creep_is_range_checked_and_meets_the_bottom_rung_at_its_top():
    from step_sim.control.speed import CREEP_A_TOOL, creep

    bottom = SPEED_LADDER[-1]
    assert creep(bottom.a_tool) == bottom
    slow = creep(CREEP_A_TOOL)
    assert slow.a_tool == CREEP_A_TOOL and 0 < slow.v_tool < bottom.v_tool
    for bad in (CREEP_A_TOOL / 2, bottom.a_tool * 1.5):
        with pytest.raises(ConfigError, match="creep acceleration"):
            creep(bad)

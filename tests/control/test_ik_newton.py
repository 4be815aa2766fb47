"""Newton steps for a path's next via (control/ik_newton.py) against the QP solve."""

import mujoco
import numpy as np
import pytest

from step_sim.control.arm_model import ARM_JOINTS, SUCTION_SITE, home_q, ik_arm_model
from step_sim.control.ik import IKSolver
from step_sim.control.ik_newton import NewtonIK, NewtonStatus, rotation_error


@pytest.fixture(scope="module")
def ik():
    m = ik_arm_model()
    return IKSolver(m, SUCTION_SITE, ARM_JOINTS, posture=home_q(m), refine_pos=5e-5,
                    refine_rot_deg=0.02)  # fmt: skip


def _newton(ik):
    return NewtonIK(ik.model, mujoco.mj_name2id(ik.model, mujoco.mjtObj.mjOBJ_SITE, ik.site))


def test_a_next_via_is_solved_on_the_branch_the_qp_solve_finds(ik):
    rng = np.random.default_rng(2)
    lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
    newton = _newton(ik)
    for _ in range(25):
        q = np.clip(home_q(ik.model) + rng.uniform(-0.8, 0.8, 6), lo + 0.1, hi - 0.1)
        goal = q + rng.normal(0.0, 0.02, 6)
        pos, R = ik.to_base(*ik.fk(goal))
        res = newton.solve(pos, R, q, 5e-5, np.deg2rad(0.02))
        assert res.converged and res.iterations <= 4
        p, Rc = ik.fk(res.q)
        assert np.linalg.norm(p - ik.fk(goal)[0]) <= 5e-5
        # the QP solve from the same start lands on the same configuration
        ik.use_newton = False
        try:
            qp = ik.solve(*ik.fk(goal), q, posture=q)
        finally:
            ik.use_newton = True
        assert qp.converged and np.abs(qp.q - res.q).max() < 5e-3


def test_a_large_turn_or_a_target_past_the_joint_range_is_left_to_the_qp_solve(ik):
    newton = _newton(ik)
    q = home_q(ik.model)
    pos, R = ik.to_base(*ik.fk(q))
    turned = R @ np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90 deg
    assert newton.solve(pos, turned, q, 5e-5, 1e-3, max_turn=0.5).status is NewtonStatus.TURN
    far = q.copy()
    far[1] = ik.model.jnt_range[1, 1] + 0.05  # axis 2 just past its range
    pos_far, R_far = ik.to_base(*ik.fk(far))
    start = far.copy()
    start[1] -= 0.06
    assert newton.solve(pos_far, R_far, start, 5e-5, 1e-3).status is NewtonStatus.LEFT_RANGE


def test_rotation_error_is_the_axis_angle_between_the_two():
    a = np.deg2rad(30.0)
    Rz = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
    v, angle = rotation_error(Rz, np.eye(3))
    assert angle == pytest.approx(a) and np.allclose(v, [0.0, 0.0, a])
    assert rotation_error(np.eye(3), np.eye(3))[1] == 0.0


def test_a_free_move_from_the_seeds_finds_the_qp_solution_or_refuses_as_it_does(ik):
    rng = np.random.default_rng(5)
    lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
    seeds = [home_q(ik.model), home_q(ik.model) + np.array([0, 0, 0, np.pi, 0, -np.pi])]
    for k in range(10):
        goal = np.clip(home_q(ik.model) + rng.uniform(-1.0, 1.0, 6), lo, hi)
        pos, R = ik.fk(goal)
        if k % 3 == 2:
            pos = pos + np.array([2.0, 0.0, 0.0])  # out of reach
        fast = ik.solve_multi(pos, R, seeds)
        ik.use_newton = False
        try:
            slow = ik.solve_multi(pos, R, seeds)
        finally:
            ik.use_newton = True
        assert fast.converged == slow.converged == (k % 3 != 2)
        if fast.converged:
            assert np.abs(fast.q - slow.q).max() < 1e-2


def test_a_repeated_solve_is_answered_from_the_memo_with_its_own_copy(ik):
    q = home_q(ik.model)
    pos, R = ik.fk(q + 0.01)
    first = ik.solve(pos, R, q, posture=q)
    n = len(ik._cache)
    first.q[:] = 99.0  # the caller's copy; the memo keeps its own
    again = ik.solve(pos, R, q, posture=q)
    assert len(ik._cache) == n and again.converged
    assert np.allclose(ik.fk(again.q)[0], pos, atol=5e-5)
    # an input that differs in the last bit is a new solve
    ik.solve(pos + 1e-12, R, q, posture=q)
    assert len(ik._cache) == n + 1

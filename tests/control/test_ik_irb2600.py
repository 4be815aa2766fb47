"""IK on the real cell arm (IRB 2600 + suction gripper) at sampled tool-down targets."""

import numpy as np

from step_sim.control.arm_model import ARM_JOINTS, SUCTION_SITE, home_q, ik_arm_model
from step_sim.control.grasp import rot_z
from step_sim.control.ik import IKSolver

DOWN = np.diag([1.0, -1.0, -1.0])  # site z along world -z


def test_reaches_sampled_tool_down_targets_within_1mm_1deg():
    model = ik_arm_model()
    ik = IKSolver(model, SUCTION_SITE, ARM_JOINTS, posture=home_q(model))
    rng = np.random.default_rng(1)
    for _ in range(10):
        r, phi = rng.uniform(0.7, 1.4), rng.uniform(-1.2, 1.2)
        pos = np.array([r * np.cos(phi), r * np.sin(phi), rng.uniform(0.1, 0.9)])
        R = rot_z(rng.uniform(-np.pi, np.pi)) @ DOWN
        res = ik.solve(pos, R, home_q(model))
        assert res.converged, (pos, res)
        p, Rg = ik.fk(res.q)
        assert np.linalg.norm(p - pos) <= 1e-3
        assert np.rad2deg(np.arccos(np.clip((np.trace(Rg.T @ R) - 1) / 2, -1, 1))) <= 1.0


def test_a_repeated_seed_is_solved_once_with_the_same_result():
    model = ik_arm_model()
    home = home_q(model)
    turned = home.copy()
    turned[0] = 1.0
    # out of reach (3 m from the base): every seed runs its iterations and fails
    far = np.array([3.0, 0.0, 0.5])
    ik = IKSolver(model, SUCTION_SITE, ARM_JOINTS, posture=home)
    calls = []
    solve = ik._solve
    ik._solve = lambda *a, **k: calls.append(a[2]) or solve(*a, **k)
    res = ik._solve_multi(far, DOWN, [home, turned, home.copy(), turned.copy()])
    assert not res.converged
    assert len(calls) == 2  # the QP ran once per distinct seed
    once = IKSolver(model, SUCTION_SITE, ARM_JOINTS, posture=home)._solve_multi(
        far, DOWN, [home, turned]
    )
    np.testing.assert_array_equal(res.q, once.q)
    assert (res.pos_err_m, res.rot_err_deg) == (once.pos_err_m, once.rot_err_deg)

import numpy as np
import pytest

from step_sim.control.ik import IKSolver
from step_sim.errors import ModelError, UnknownNameError
from tests.control.arm_fixture import JOINTS, arm_model

# elbow-up, wrist flexed so the tool points down: the working posture over a bin
POSTURE = np.deg2rad([0.0, 20.0, 10.0, 0.0, 60.0, 0.0])


def solver():
    return IKSolver(arm_model(), "suction_site", JOINTS, posture=POSTURE)


def test_reaches_sampled_reachable_targets_within_1mm_1deg():
    ik = solver()
    rng = np.random.default_rng(0)
    lo, hi = ik.model.jnt_range[:, 0], ik.model.jnt_range[:, 1]
    hits = 0
    for _ in range(12):
        # a reachable target: FK of a configuration near the working posture
        q_goal = np.clip(POSTURE + rng.uniform(-0.6, 0.6, 6), lo, hi)
        pos, R = ik.fk(q_goal)
        res = ik.solve(pos, R, POSTURE)
        p_got, R_got = ik.fk(res.q)
        assert res.converged, res
        assert np.linalg.norm(p_got - pos) <= 1e-3
        ang = np.arccos(np.clip((np.trace(R_got.T @ R) - 1) / 2, -1, 1))
        assert np.rad2deg(ang) <= 1.0
        assert np.all(res.q >= lo - 1e-6) and np.all(res.q <= hi + 1e-6)
        hits += 1
    assert hits == 12


def test_unreachable_target_reports_not_converged():
    ik = solver()
    res = ik.solve(np.array([3.0, 0.0, 0.5]), np.eye(3))
    assert not res.converged
    assert res.pos_err_m > 0.5


def test_world_base_transform():
    base = np.array([1.0, -2.0, 0.3])
    Rz = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    ik = IKSolver(arm_model(), "suction_site", JOINTS, posture=POSTURE, base_pos=base, base_R=Rz)
    pos, R = ik.fk(POSTURE + 0.2)
    res = ik.solve(pos, R)
    assert res.converged
    np.testing.assert_allclose(ik.fk(res.q)[0], pos, atol=1e-3)


def test_bad_names():
    with pytest.raises(UnknownNameError, match="suction_site"):
        IKSolver(arm_model(), "nope", JOINTS)
    with pytest.raises(ModelError):
        IKSolver(arm_model(), "suction_site", JOINTS[:5])

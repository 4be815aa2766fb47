import numpy as np
import pytest

from step_sim.rl.gae import vector_gae


def test_vector_gae_hand_computed():
    # one env, T=2, two objectives; episode ends after step 1 (index 1)
    r = np.array([[[1.0, -2.0]], [[0.5, -1.0]]])
    v = np.array([[[0.2, -0.5]], [[0.1, -0.3]]])
    d = np.array([[0], [1]])
    last = np.array([[9.0, 9.0]])  # must be ignored: the episode ended
    adv, ret = vector_gae(r, v, d, last, gamma=0.9, lam=0.5)
    # t=1: delta = r1 - v1 (no bootstrap)
    d1 = np.array([0.5 - 0.1, -1.0 + 0.3])
    # t=0: delta = r0 + 0.9 v1 - v0 ; A0 = delta0 + 0.9*0.5*A1
    d0 = np.array([1.0 + 0.9 * 0.1 - 0.2, -2.0 + 0.9 * -0.3 + 0.5])
    assert adv[1, 0] == pytest.approx(d1)
    assert adv[0, 0] == pytest.approx(d0 + 0.45 * d1)
    assert ret == pytest.approx(adv + v)


def test_bootstrap_when_not_done():
    r = np.zeros((1, 1, 2))
    v = np.zeros((1, 1, 2))
    adv, _ = vector_gae(r, v, np.zeros((1, 1)), np.array([[2.0, -3.0]]), gamma=1.0, lam=0.97)
    assert adv[0, 0] == pytest.approx([2.0, -3.0])


def test_objectives_are_independent():
    rng = np.random.default_rng(0)
    r, v = rng.normal(size=(5, 3, 2)), rng.normal(size=(5, 3, 2))
    d = (rng.random((5, 3)) < 0.3).astype(float)
    last = rng.normal(size=(3, 2))
    adv, _ = vector_gae(r, v, d, last)
    r2 = r.copy()
    r2[..., 1] += 10
    adv2, _ = vector_gae(r2, v, d, last)
    assert np.allclose(adv[..., 0], adv2[..., 0]) and not np.allclose(adv[..., 1], adv2[..., 1])

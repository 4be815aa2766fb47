"""The gripper's seal lookup (sim/gripper.py): the compiled and the numpy version agree."""

from types import SimpleNamespace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from step_sim.sim import gripper as G
from step_sim.sim._seal_kernel import HAVE_NUMBA


def _state(rng, n_contacts=40):
    """Synthetic MuJoCo state: geoms 0-5 are the cup lips, 6-8 boxes, 9-11 other geoms;
    contacts between random pairs, box poses and cup sites near the box faces."""
    g = G.SuctionGripper.__new__(G.SuctionGripper)
    g._cup_of_geom = np.array([0, 1, 2, 3, 4, 5, -1, -1, -1, -1, -1, -1])
    g._box_of_geom = np.array([-1] * 6 + [0, 1, 2] + [-1] * 3)
    g._box_geom_ids = np.array([6, 7, 8])
    g._cup_site_ids = np.arange(6)
    g._box_half = rng.uniform(0.03, 0.2, size=(3, 3))
    g._seal_box, g._seal_face = np.full(6, -1), np.full(6, -1)
    pairs = rng.integers(0, 12, size=(n_contacts, 2))
    # bias toward cup-box pairs, both orders
    pairs[::2, 0] = rng.integers(0, 6, size=len(pairs[::2]))
    pairs[::2, 1] = rng.integers(6, 9, size=len(pairs[::2]))
    pairs[1::4] = pairs[1::4, ::-1]
    frame = np.zeros((n_contacts, 9))
    frame[:, :3] = Rotation.random(n_contacts, random_state=rng.integers(1 << 31)).apply([1, 0, 0])
    xmat = Rotation.random(12, random_state=rng.integers(1 << 31)).as_matrix().reshape(12, 9)
    data = SimpleNamespace(
        ncon=n_contacts,
        contact=SimpleNamespace(geom1=pairs[:, 0].astype(np.int32),
                                geom2=pairs[:, 1].astype(np.int32), frame=frame),
        geom_xmat=xmat,
        geom_xpos=rng.normal(0, 0.05, size=(12, 3)),
        site_xpos=rng.normal(0, 0.12, size=(6, 3)),
    )  # fmt: skip
    return g, SimpleNamespace(data=SimpleNamespace(ptr=data))


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
def test_compiled_and_numpy_seal_lookups_agree():
    rng = np.random.default_rng(0)
    sealed = 0
    for _ in range(300):
        g, physics = _state(rng)
        g.compiled = True
        fast = g._sealed(physics)
        g.compiled = False
        slow = g._sealed(physics)
        assert all(np.array_equal(a, b) for a, b in zip(fast, slow, strict=True))
        sealed += int((fast[0] >= 0).sum())
    assert sealed > 50  # the draws do exercise sealing cups, not only misses

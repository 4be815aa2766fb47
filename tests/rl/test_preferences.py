import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.rl.preferences import PreferenceSampler, parse_preference, preference_set


def test_set_on_simplex():
    p = preference_set(50)
    assert p.shape == (50, 2)
    assert np.allclose(p.sum(1), 1.0) and (p >= 0).all()
    assert p[:, 0].min() == 0.0 and p[:, 0].max() == 1.0
    assert len(np.unique(p[:, 0])) == 50


def test_sampling_seeded_and_covers_set():
    a = PreferenceSampler(np.random.default_rng(5))
    b = PreferenceSampler(np.random.default_rng(5))
    xs = np.stack([a.sample() for _ in range(2000)])
    ys = np.stack([b.sample() for _ in range(2000)])
    assert np.array_equal(xs, ys)
    assert np.allclose(xs.sum(1), 1.0)
    assert len(np.unique(xs[:, 0])) == 50


def test_fixed_preference():
    s = PreferenceSampler(np.random.default_rng(0), fixed=(1.0, 0.0))
    assert np.array_equal(s.sample(), [1.0, 0.0])


@pytest.mark.parametrize("bad", ["0.5", "0.7,0.7", "-0.1,1.1", "a,b"])
def test_parse_rejects(bad):
    with pytest.raises(ConfigError):
        parse_preference(bad)


def test_parse_ok():
    assert np.allclose(parse_preference("0.95,0.05"), [0.95, 0.05])


def test_focused_sampling():
    s = PreferenceSampler(np.random.default_rng(0), focus=0.5, focus_low=0.85)
    xs = np.stack([s.sample() for _ in range(4000)])
    assert np.allclose(xs.sum(1), 1.0) and (xs >= 0).all()
    share = (xs[:, 0] >= 0.85).mean()
    assert 0.5 < share < 0.62  # half focused + the set's own points >= 0.85 (~8 of 50)

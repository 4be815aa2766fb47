"""The interval helpers behind the physics rows."""

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.stats import Interval, bootstrap, bootstrap_mean, percentile_bounds, resample, wilson


def test_wilson_matches_the_closed_form():
    # 8 of 10: the textbook Wilson 95 % interval is [0.490, 0.943]
    iv = wilson(8, 10)
    assert iv.value == pytest.approx(0.8)
    assert iv.lo == pytest.approx(0.4902, abs=1e-3) and iv.hi == pytest.approx(0.9433, abs=1e-3)
    assert iv.n == 10


def test_wilson_edges_stay_inside_zero_one():
    zero, full = wilson(0, 20), wilson(20, 20)
    assert zero.lo == 0.0 and 0 < zero.hi < 0.2  # 0 of 20 still admits ~16 %
    assert full.hi == pytest.approx(1.0) and 0.8 < full.lo < 1.0
    assert wilson(0, 0) == Interval(0.0, 0.0, 1.0, 0)
    with pytest.raises(ConfigError, match="successes"):
        wilson(3, 2)


def test_bootstrap_mean_is_seeded_and_covers_the_mean():
    x = np.random.default_rng(1).normal(5.0, 1.0, 200)
    a, b = bootstrap_mean(x, seed=3), bootstrap_mean(x, seed=3)
    assert a == b
    assert a.lo < a.value < a.hi and a.value == pytest.approx(x.mean())
    # about 1.96 standard errors either side
    se = x.std(ddof=1) / np.sqrt(x.size)
    assert (a.hi - a.lo) == pytest.approx(2 * 1.96 * se, rel=0.2)
    assert bootstrap_mean([2.5]) == Interval(2.5, 2.5, 2.5, 1)
    assert bootstrap_mean([]).n == 0
    with pytest.raises(ConfigError, match="draws"):
        bootstrap_mean(x, draws=0)


def test_interval_text_and_scaling():
    iv = wilson(1, 4).scaled(100)
    assert iv.text() == "25.0 [4.6, 69.9]"
    assert Interval(0, 0, 1, 0).text() == "-"
    assert iv.to_json(1) == {"value": 25.0, "lo": 4.6, "hi": 69.9, "n": 4}


def test_one_resampling_behind_every_bootstrap():
    x = np.random.default_rng(2).normal(size=40)
    idx = resample(x.size, seed=5)
    assert idx.shape == (2000, 40) and idx.min() >= 0 and idx.max() < 40
    # the mean's interval is the general one applied to the mean
    iv = bootstrap_mean(x, seed=5)
    assert bootstrap(lambda i: x[i].mean(), x.size, seed=5) == (iv.lo, iv.hi)
    lo, hi = percentile_bounds(np.c_[x, 2 * x])  # a vector statistic: one bound per column
    assert hi[1] == pytest.approx(2 * hi[0])
    with pytest.raises(ConfigError, match="draws"):
        resample(3, draws=0)
    with pytest.raises(ConfigError, match="level"):
        percentile_bounds(x, level=1.0)

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.rl.pareto import hypervolume, pareto_mask, sweep_preferences, write_pareto


def test_hypervolume_single_point():
    assert hypervolume([0.8], [50.0]) == pytest.approx(0.1 * 20)


def test_hypervolume_two_points_hand_computed():
    # (0.9, 60) and (0.8, 40): boxes 0.2x10 and 0.1x30 overlap in 0.1x10
    assert hypervolume([0.9, 0.8], [60.0, 40.0]) == pytest.approx(0.2 * 10 + 0.1 * 30 - 0.1 * 10)


def test_hypervolume_ignores_dominated_and_outside():
    base = hypervolume([0.9, 0.8], [60.0, 40.0])
    assert hypervolume(
        [0.9, 0.8, 0.85, 0.6, 0.95], [60.0, 40.0, 65.0, 10.0, 80.0]
    ) == pytest.approx(base)
    assert hypervolume([0.6], [10.0]) == 0.0


def test_pareto_mask():
    m = pareto_mask(np.array([0.9, 0.8, 0.85]), np.array([60.0, 40.0, 65.0]))
    assert m.tolist() == [True, True, False]


def test_sweep_and_files(tmp_path):
    prefs = sweep_preferences(21)
    assert prefs.shape == (21, 2) and np.allclose(prefs.sum(1), 1)
    rows = [{"w_space": w, "util_mean": 70 + 20 * w, "time_mean": 30 + 40 * w} for w in prefs[:, 0]]
    res = write_pareto(rows, tmp_path)
    assert (tmp_path / "pareto.csv").exists() and (tmp_path / "pareto.png").exists()
    assert res["points"] == 21 and len(res["front"]) == 21 and res["hypervolume"] > 0


def test_sweep_extra_preferences():
    prefs = sweep_preferences(21, (0.97, 0.95, 0.99))
    assert len(prefs) == 23  # 0.95 is already on the uniform grid
    assert np.all(np.diff(prefs[:, 0]) > 0) and np.allclose(prefs.sum(1), 1.0)
    with pytest.raises(ConfigError, match=r"\[0, 1\]"):
        sweep_preferences(21, (1.5,))


def test_hypervolume_interval_resamples_episodes_jointly():
    from step_sim.rl.pareto import hypervolume_interval

    rng = np.random.default_rng(0)
    shift = rng.normal(0, 0.03, 50)  # an episode effect shared by both preferences
    util = np.stack([0.80 + shift, 0.85 + shift])
    time = np.stack([40 + 0 * shift, 55 + 0 * shift])
    ci = hypervolume_interval(util, time, draws=500)
    assert ci.value == pytest.approx(hypervolume(util.mean(1), time.mean(1)))
    assert ci.lo < ci.value < ci.hi and ci.n == 50
    flat = hypervolume_interval(np.full((2, 5), 0.8), np.full((2, 5), 40.0), draws=50)
    assert flat.lo == flat.value == flat.hi == pytest.approx(0.1 * 30)
    with pytest.raises(ConfigError, match="one shape"):
        hypervolume_interval(util, time[:, :3])


def test_the_paired_hypervolume_difference_cancels_the_shared_stream_variation():
    from step_sim.rl.pareto import hypervolume_difference_interval, hypervolume_interval

    rng = np.random.default_rng(0)
    stream = rng.normal(0, 0.05, 60)  # each episode's stream moves every policy's util alike
    util = 0.8 + stream + np.linspace(-0.05, 0.05, 5)[:, None]
    time = np.linspace(30, 60, 5)[:, None] + rng.normal(0, 1, (5, 60))
    better = (util + 0.01, time)
    d = hypervolume_difference_interval((util, time), better, draws=400)
    alone = hypervolume_interval(util, time, draws=400)
    assert d.lo > 0 and d.hi - d.lo < (alone.hi - alone.lo) / 3
    same = hypervolume_difference_interval((util, time), (util, time), draws=50)
    assert same.value == same.lo == same.hi == 0
    with pytest.raises(ConfigError, match="one shape"):
        hypervolume_difference_interval((util, time), (util[:, :3], time[:, :3]))

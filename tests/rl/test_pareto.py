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

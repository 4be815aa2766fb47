"""The seal model's sensitivity knob (sim/gripper.py ``SealModel.scaled``): taped and
labelled seals scaled, smooth kept ideal, a factor that leaves [0, 1] refused in one line."""

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.sim.gripper import SealModel, check_seal_scale, max_seal_scale


def test_the_defaults_are_marked_as_estimates_with_their_study():
    doc = SealModel.__doc__
    assert "estimates" in doc and "experiments/results/seal_sensitivity.md" in doc


@pytest.mark.parametrize("factor", [0.7, 1.3, 0.5, 2.0])
def test_scaled_scales_taped_and_labeled_and_keeps_smooth_ideal(factor):
    s = SealModel.scaled(factor)
    base = SealModel()
    assert s.smooth == 1.0
    assert s.taped == pytest.approx(base.taped * factor)
    assert s.labeled == pytest.approx(base.labeled * factor)
    assert [s.efficiency(c) for c in (0, 1, 2)] == [s.smooth, s.taped, s.labeled]


def test_scale_one_is_the_default_model_and_numpy_numbers_are_read():
    assert SealModel.scaled(1.0) == SealModel() == SealModel.scaled(1)
    assert SealModel.scaled(np.float64(0.7)) == SealModel.scaled(0.7)


def test_the_largest_scale_brings_the_taped_seal_to_one():
    assert max_seal_scale() == pytest.approx(1 / 0.45)
    s = SealModel.scaled(max_seal_scale())
    assert s.taped == 1.0 and 0 < s.labeled < 1


@pytest.mark.parametrize("factor", [0.0, -0.7, 2.3, float("nan"), float("inf"), True, "0.7", None])
def test_a_scale_outside_the_range_is_one_line_naming_it(factor):
    with pytest.raises(ConfigError) as exc:
        SealModel.scaled(factor)
    msg = str(exc.value)
    assert "\n" not in msg and "(0, 2.222]" in msg
    with pytest.raises(ConfigError):
        check_seal_scale(factor)

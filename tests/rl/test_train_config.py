"""The STEP config types and their checks (rl/train_config.py): the dict round trip checks
every field on the way in, and a bad field fails in one line naming it."""

import dataclasses

import pytest

from step_sim.errors import ConfigError, UnknownNameError
from step_sim.rl.train_config import (
    ADVANTAGE_NORMS,
    ModelConfig,
    TrainConfig,
    check_config,
    config_from_dict,
    config_to_dict,
)


def test_the_defaults_round_trip_through_a_dict():
    cfg = TrainConfig(fixed_preference=(0.9, 0.1), faces=("top", "front"))
    data = config_to_dict(cfg)
    data["faces"], data["fixed_preference"] = list(cfg.faces), [0.9, 0.1]  # as JSON gives
    assert config_from_dict(data) == cfg


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"lr": 0.0}, "config field lr 0.0 must be > 0"),
        ({"model": ModelConfig(d_model=10, n_heads=4)}, "must be a multiple of model.n_heads"),
        ({"model": ModelConfig(face_features=4)}, "config field model.face_features 4"),
        ({"faces": ("top", "top")}, "config field faces"),
        ({"fixed_preference": (0.3, 0.4)}, "config field fixed_preference"),
        ({"cost_model": ""}, "config field cost_model"),
        ({"teacher_key_unit": 1.0}, "needs teacher_horizon 0"),
    ],
)
def test_a_bad_field_fails_naming_it(change, message):
    with pytest.raises(ConfigError, match=message):
        check_config(dataclasses.replace(TrainConfig(), **change))


@pytest.mark.parametrize("field", ["placement", "end_rule", "advantage_norm"])
def test_an_unknown_name_lists_the_allowed_ones(field):
    with pytest.raises(UnknownNameError, match=f"config field {field}"):
        check_config(dataclasses.replace(TrainConfig(), **{field: "nope"}))
    assert ADVANTAGE_NORMS == ("scalarized", "per-objective")


def test_a_dict_that_is_not_a_config_is_refused():
    with pytest.raises(ConfigError, match="dict 'model'"):
        config_from_dict({"lr": 1.0})
    data = config_to_dict(TrainConfig())
    with pytest.raises(ConfigError, match="does not match TrainConfig"):
        config_from_dict({**data, "nope": 1})

"""The error hierarchy: one base, readable messages that list the allowed names."""

import pytest

from step_sim import errors
from step_sim.errors import StepSimError, UnknownNameError, unknown_name


def test_every_error_derives_from_the_base():
    for name in errors.__all__:
        obj = getattr(errors, name)
        if isinstance(obj, type):
            assert issubclass(obj, StepSimError), name


def test_unknown_name_lists_allowed_values_sorted():
    err = unknown_name("policy", "nope", ["b", "a"])
    assert isinstance(err, UnknownNameError)
    assert str(err) == "unknown policy 'nope'; allowed: a, b"


def test_unknown_name_is_catchable_as_key_error_and_config_error():
    with pytest.raises(KeyError):
        raise unknown_name("task", "x", ["y"])
    with pytest.raises(errors.ConfigError):
        raise unknown_name("task", "x", ["y"])

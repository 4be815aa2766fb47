"""A preference: two weights on the simplex, checked once (packing.preference)."""

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.packing.preference import DEFAULT_PREFERENCE, Preference


def test_a_preference_reads_numbers_text_and_itself():
    assert Preference.of("0.3,0.7") == Preference.of([0.3, 0.7]) == Preference(0.3, 0.7)
    p = Preference.of((1, 0))
    assert Preference.of(p) is p
    assert tuple(p) == (1.0, 0.0) and len(p) == 2
    assert np.asarray(p, float).tolist() == [1.0, 0.0] and p.array().dtype == np.float64
    assert DEFAULT_PREFERENCE.text() == "0.5,0.5"


@pytest.mark.parametrize(
    "bad, msg",
    [((0.3, 0.4), "sum to 1"), ((2.0, -1.0), ">= 0"), ("a,b", "two numbers"), ((1,), "2 weights")],
)
def test_a_preference_off_the_simplex_is_refused_in_one_line(bad, msg):
    with pytest.raises(ConfigError, match=msg):
        Preference.of(bad)

"""The spec's checks (step_sim/episode_checks.py): every bad field fails in one line
naming it, before anything is built."""

import pytest

from step_sim.episode_checks import LEARNED_PLACEMENTS, PLACEMENT_CHOICES, START_RULES
from step_sim.episodes import EpisodeSpec
from step_sim.errors import ConfigError, UnknownNameError
from step_sim.packing.placements import PLACEMENTS

CHECKPOINTS = "assets/checkpoints/"


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"policy": "nope"}, "unknown policy 'nope'"),
        ({"preference": (0.0, 0.0)}, "must sum to 1"),
        ({"preference": (1.5, -0.5)}, "weights must be >= 0"),
        ({"buffer_size": 0}, "buffer size 0"),
        ({"index": -1}, "episode index -1"),
        ({"cost_model": "missing.json"}, "cost model 'missing.json'"),
        ({"checkpoint": "nope.pt"}, "checkpoint 'nope.pt'"),
        ({"placement": "best"}, "unknown placement module 'best'"),
        ({"simulations": 0}, "simulations 0"),
        ({"start_rule": "fastest"}, "unknown start-level rule 'fastest'"),
        ({"max_items": 3}, "need a physics task"),
        ({"task": "pack_buffer4"}, "unknown task 'pack_buffer4'"),
        ({"task": "pack_buffer3", "buffer_size": 5}, "task pack_buffer3 has k=3"),
        ({"task": "pack_buffer3", "max_items": 0}, "max_items 0"),
        ({"task": "pack_buffer3", "video": "v.avi"}, "must end in .mp4"),
        ({"faces": ("top", "bottom")}, "unknown face 'bottom'"),
        ({"faces": ()}, "at least one face"),
        ({"policy_options": {"checkpoint": "x.pt"}}, "is the spec field 'checkpoint'"),
        ({"policy_options": {"top": [6]}}, "is not a number or text"),
        ({"policy_options": [("top", 6), ("top", 5)]}, "name an option twice"),
        ({"placement_checkpoint": CHECKPOINTS + "gopt_placement.pt"}, "needs a learned placement"),
        ({"placement": "learned", "placement_checkpoint": "nope.pt"}, "'nope.pt' does not exist"),
        ({"seal_scale": 0.7}, "seal scale 0.7 needs a physics task"),
        ({"seal_scale": True}, "seal scale True must be a finite number"),
        ({"task": "pack_buffer3", "seal_scale": 3.0}, r"seal scale 3.0 outside \(0, 2.222\]"),
        ({"task": "pack_buffer3", "seal_scale": 0.0}, r"seal scale 0.0 outside \(0, 2.222\]"),
    ],
)
def test_bad_values_fail_in_one_line(kwargs, match):
    with pytest.raises(ConfigError, match=match) as err:
        EpisodeSpec(**kwargs)
    assert "\n" not in str(err.value)
    if "unknown" in match:
        assert isinstance(err.value, UnknownNameError)


def test_the_names_a_spec_allows():
    assert START_RULES[0] == EpisodeSpec().start_rule  # the first rule is the default
    assert set(PLACEMENT_CHOICES) == set(PLACEMENTS) | set(LEARNED_PLACEMENTS)
    for rule in START_RULES:
        assert EpisodeSpec(start_rule=rule).start_rule == rule


def test_fields_are_normalised_when_the_spec_is_made():
    spec = EpisodeSpec(faces="top", policy_options={"b": 1, "a": "x"}, preference="0.3,0.7")
    assert spec.faces == ("top",)
    assert spec.policy_options == (("a", "x"), ("b", 1))
    assert tuple(spec.preference.array()) == (0.3, 0.7)

"""The env's end rules: none-fits (nothing in the buffer fits) and head-fits-nowhere."""

import numpy as np
import pytest

from step_sim.errors import RecordError, UnknownNameError
from step_sim.packing import FACES, PackingEnv, validate_record
from step_sim.packing.end_rules import END_RULES, EndRule

from .helpers import play_random


def _play(rule, seed, policy_seed=0, k=3):
    env = PackingEnv(buffer_size=k, end_rule=rule)
    return env, play_random(env, seed, policy_seed)


def test_the_rules_are_named_and_an_unknown_one_lists_them():
    assert END_RULES == ("none-fits", "head-fits-nowhere")
    assert PackingEnv(end_rule="head-fits-nowhere").config.end_rule is EndRule.HEAD_FITS_NOWHERE
    with pytest.raises(UnknownNameError, match="head-fits-nowhere"):
        PackingEnv(end_rule="first-fit")


def test_head_fits_nowhere_ends_once_the_oldest_item_has_no_face():
    for rule, ends in (("none-fits", False), ("head-fits-nowhere", True)):
        env = PackingEnv(buffer_size=3, end_rule=rule)
        env.reset(seed=0)
        head = env.buffer[0].id
        done = False
        for face in FACES:
            _, done = env.forbid(head, face)
        assert env.action_mask[len(FACES) :].any()  # the others still fit
        assert done is ends


def test_head_fits_nowhere_ends_no_later_and_at_an_empty_head_row():
    lengths = {r: [] for r in END_RULES}
    for seed in range(12):
        for rule in END_RULES:
            env, obs = _play(rule, seed)
            lengths[rule].append(len(env.placements))
            if rule == "head-fits-nowhere":
                assert not obs["action_mask"][: len(FACES)].any()
    # the same stream and policy draws: the head rule stops at or before none-fits' end,
    # and strictly before it in some episodes (a box waits at the head while others fit)
    assert all(
        h <= n for h, n in zip(lengths["head-fits-nowhere"], lengths["none-fits"], strict=True)
    )
    assert sum(lengths["head-fits-nowhere"]) < sum(lengths["none-fits"])


def test_the_record_names_its_rule_and_validate_checks_it():
    env, _ = _play("head-fits-nowhere", 1)
    rec = env.record("random", (0.5, 0.5))
    assert rec["env"]["end_rule"] == "head-fits-nowhere"
    validate_record(rec)
    plain, _ = _play("none-fits", 1)
    assert "end_rule" not in plain.record("random", (0.5, 0.5))["env"]  # the default
    with pytest.raises(RecordError, match="env.end_rule 'sometimes'; allowed: none-fits"):
        validate_record({**rec, "env": {**rec["env"], "end_rule": "sometimes"}})


def test_each_rule_decides_on_the_mask():
    from step_sim.packing.end_rules import episode_over

    n = len(FACES)
    head_blocked = np.zeros(3 * n, bool)
    head_blocked[n + 1] = True  # only the second item has a feasible face
    assert not episode_over(EndRule.NONE_FITS, head_blocked)
    assert episode_over(EndRule.HEAD_FITS_NOWHERE, head_blocked)
    for rule in EndRule:
        assert episode_over(rule, np.zeros(3 * n, bool))
        assert not episode_over(rule, np.ones(3 * n, bool))


def test_the_bin_is_closed_on_the_head_box_only_by_its_rule():
    from step_sim.packing.end_rules import closed_on_head

    n = len(FACES)
    head_blocked = np.zeros(3 * n, bool)
    head_blocked[n + 1] = True
    assert closed_on_head(EndRule.HEAD_FITS_NOWHERE, head_blocked)
    assert not closed_on_head(EndRule.NONE_FITS, head_blocked)
    # nothing fits at all: the bin is full, not closed on its head box
    assert not closed_on_head(EndRule.HEAD_FITS_NOWHERE, np.zeros(3 * n, bool))
    assert not closed_on_head(EndRule.HEAD_FITS_NOWHERE, np.ones(3 * n, bool))


def test_the_env_names_the_head_item_it_closed_on():
    closed = 0
    for seed in range(6):
        env, obs = _play("head-fits-nowhere", seed)
        head = env.closed_on_head()
        if obs["action_mask"].any():  # ended on the head item alone
            assert head == env.buffer[0].id
            closed += 1
        else:
            assert head is None
        assert _play("none-fits", seed)[0].closed_on_head() is None
    assert closed >= 3  # most random episodes end on a head box that fits nowhere

"""Narrow items kept off the keep-out blocks' tops (``EnvConfig.block_top_min_y``)."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.bins import BINS
from step_sim.errors import ConfigError
from step_sim.packing import PackingEnv, validate_record
from step_sim.packing.block_tops import block_tops, on_block_top
from step_sim.packing.faces import N_FACES
from step_sim.packing.placement import NO_PROPOSAL

from .helpers import play_random

WHOLE = BINS["whole"]


def _env(min_y: int, placement: str = "contact-tool") -> PackingEnv:
    return PackingEnv(
        bin_size=WHOLE.size, keep_out=WHOLE.keep_out, buffer_size=3,
        placement=placement, block_top_min_y=min_y,
    )  # fmt: skip


def _narrow_on_tops(rec) -> list:
    tops = block_tops(WHOLE.keep_out)
    return [
        p for p in rec["placements"]
        if p["size"][1] < 3 and on_block_top(tops, [*p["size"], *p["position"]])
    ]  # fmt: skip


def test_on_block_top_needs_the_footprint_over_a_block_and_its_bottom_at_the_top():
    tops = block_tops(WHOLE.keep_out)
    assert tops == [((0, 0, 2, 2), 2), ((0, 12, 2, 14), 2)]
    assert on_block_top(tops, [2, 1, 1, 0, 12, 2])
    assert on_block_top(tops, [2, 2, 1, 1, 1, 2])  # overlaps one cell of the block
    assert not on_block_top(tops, [2, 1, 1, 0, 12, 3])  # above the top: on a box
    assert not on_block_top(tops, [2, 1, 1, 2, 12, 2])  # beside the block


@pytest.mark.parametrize("placement", ["contact-tool", "heuristic-tool", "contact"])
def test_no_narrow_item_rests_on_a_block_top_and_records_validate(placement):
    found_open = 0
    for seed in range(4):
        env = _env(3, placement)
        play_random(env, seed, seed)
        rec = env.record("random", (0.5, 0.5))
        assert _narrow_on_tops(rec) == []
        assert rec["env"]["block_top_min_y"] == 3
        validate_record(rec)
        open_env = _env(0, placement)
        play_random(open_env, seed, seed)
        found_open += len(_narrow_on_tops(open_env.record("random", (0.5, 0.5))))
    assert found_open > 0  # without the rule random play does put narrow items there


def test_the_rule_moves_only_the_proposals_it_names():
    ruled, open_ = _env(3), _env(0)
    ruled.reset(seed=3)
    open_.reset(seed=3)
    tops = block_tops(WHOLE.keep_out)
    for a in range(3 * N_FACES):
        row_o, row_r = open_._rows[a], ruled._rows[a]
        narrow = open_._keys[a] != NO_PROPOSAL and row_o[1] < 3 and on_block_top(tops, row_o)
        if not narrow:
            assert row_r.tolist() == row_o.tolist()
        elif ruled._keys[a] != NO_PROPOSAL:
            assert not on_block_top(tops, row_r) or row_r[1] >= 3


def test_a_bad_limit_is_refused_before_the_env_is_built():
    with pytest.raises(ConfigError, match="block_top_min_y"):
        _env(-1)


def _moved_action(env, tops) -> int | None:
    """An action whose module proposal rests a narrow item on a block top (so the rule
    moved it), or None."""
    for slot, item in enumerate(env._state.buffer):
        for fi in range(N_FACES):
            a = slot * N_FACES + fi
            if env._keys[a] == NO_PROPOSAL:
                continue
            rows, keys = env.placement.propose_array(env._state.bin, [env._info[item.dims][fi]])
            if keys[0] != NO_PROPOSAL and rows[0][1] < 3 and on_block_top(tops, rows[0]):
                return a
    return None


def test_a_moved_proposal_keeps_off_the_items_excluded_spots_too():
    from step_sim.packing.placement_tool import on_spots

    tops = block_tops(WHOLE.keep_out)
    env, rng, a = _env(3), np.random.default_rng(0), None
    env.reset(seed=0)
    for _ in range(200):
        a = _moved_action(env, tops)
        if a is not None:
            break
        valid = np.flatnonzero(env._mask)
        _, _, term, trunc, _ = env.step(int(rng.choice(valid)))
        if term or trunc:
            env.reset(seed=int(rng.integers(1 << 30)))
    assert a is not None, "random play never proposed a narrow item on a block top"
    item = env._state.buffer[a // N_FACES]
    row = env._rows[a].astype(int)
    env.exclude_spot(item.id, row[3:6], row[:3])
    spot = (row[3], row[4], row[3] + row[0], row[4] + row[1])
    new = env._rows[a]
    assert env._keys[a] == NO_PROPOSAL or not (
        on_spots([spot], new[3:5], new[:2]) or (new[1] < 3 and on_block_top(tops, new))
    )

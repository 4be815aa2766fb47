"""Kept-out cells (``EnvConfig.keep_out``, the whole bin's corner fillers): filled from the
start, never taken by an item, named in the record and checked by the validator."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.bins import BINS
from step_sim.errors import ConfigError, RecordError
from step_sim.packing import PackingEnv, validate_record

from .helpers import play_random

WHOLE = BINS["whole"]


def _episode(seed: int = 0, **kw) -> tuple[PackingEnv, dict]:
    env = PackingEnv(bin_size=WHOLE.size, keep_out=WHOLE.keep_out, buffer_size=3, **kw)
    play_random(env, seed, seed)
    return env, env.record("random", (0.5, 0.5))


def _kept(lo, hi):
    return {(i, j, k) for i in range(lo[0], hi[0]) for j in range(lo[1], hi[1])
            for k in range(lo[2], hi[2])}  # fmt: skip


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_no_item_takes_a_kept_out_cell_and_the_record_validates(seed):
    env, rec = _episode(seed)
    kept = set().union(*(_kept(lo, hi) for lo, hi in WHOLE.keep_out))
    for p in rec["placements"]:
        cells = _kept(p["position"], np.add(p["position"], p["size"]))
        assert not cells & kept
    assert rec["bin"] == "whole" and len(rec["keep_out"]) == 2
    validate_record(rec)
    # utilization is of the whole grid, fillers not counted as packed
    vol = sum(int(np.prod(p["size"])) for p in rec["placements"])
    assert rec["utilization"] == pytest.approx(vol / WHOLE.cells)


def test_the_fillers_stand_in_the_height_map_from_the_start():
    env = PackingEnv(bin_size=WHOLE.size, keep_out=WHOLE.keep_out, buffer_size=3)
    env.reset(seed=0)
    hm = env._state.bin.heightmap
    assert hm[:2, :2].tolist() == [[2, 2], [2, 2]] and hm[:2, 12:].tolist() == [[2, 2], [2, 2]]
    assert hm[2:, 2:12].max() == 0


def test_the_validator_checks_the_bin_name_against_its_keep_out():
    _, rec = _episode(0)
    bare = {k: v for k, v in rec.items() if k != "keep_out"}
    with pytest.raises(RecordError, match="bin 'whole' is"):
        validate_record(bare)
    with pytest.raises(RecordError, match="unknown|allowed: paper, whole"):
        validate_record(rec | {"bin": "pallet"})


def test_an_item_may_rest_on_a_filler_only_where_the_record_keeps_it_out():
    # a 2 x 2 x 1 item on top of the near-left filler: supported by it, floating without it
    env = PackingEnv(bin_size=WHOLE.size, keep_out=WHOLE.keep_out, buffer_size=1,
                     faces=("top",), placement="heuristic")  # fmt: skip
    env.reset(seed=0)
    rec = env.record("x", (0.5, 0.5))
    item = {"id": 0, "dims": [2, 2, 1], "surfaces": rec["items"][0]["surfaces"]}
    placement = {"item": 0, "face": "top", "rotated": False, "position": [0, 0, 2],
                 "size": [2, 2, 1], "time_cost": 0.0}  # fmt: skip
    rec = rec | {"items": [item], "placements": [placement], "utilization": 4 / WHOLE.cells,
                 "cost_model": {"name": "table"}, "total_time": 0.0}  # fmt: skip
    validate_record(rec)
    custom = {k: v for k, v in rec.items() if k not in ("keep_out", "bin")}
    with pytest.raises(RecordError, match="float|support"):
        validate_record(custom)


@pytest.mark.parametrize(
    "keep_out", [(((0, 0, 0), (20, 1, 1)),), ((0, 0, 0),), (((0, 0), (1, 1)),)]
)
def test_a_malformed_keep_out_is_refused_before_the_env_is_built(keep_out):
    with pytest.raises(ConfigError, match="keep_out"):
        PackingEnv(bin_size=WHOLE.size, keep_out=keep_out)


def test_the_paper_bin_records_name_it_and_keep_nothing_out():
    env = PackingEnv(buffer_size=3)
    env.reset(seed=0)
    rec = env.record("x", (0.5, 0.5))
    assert rec["bin"] == "paper" and "keep_out" not in rec

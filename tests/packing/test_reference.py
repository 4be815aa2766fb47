import argparse
import json

import numpy as np
import pytest

from step_sim.packing import PackingEnv
from step_sim.packing.baselines import ReorientSpacePolicy
from step_sim.packing.reference import NaiveEnv


def _episode(env_cls, seed):
    env = env_cls(buffer_size=2)
    obs, _ = env.reset(seed=seed)
    pol = ReorientSpacePolicy()
    seen = [obs]
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        seen.append(obs)
        done = term or trunc
    return env.record("reorient-space", [1, 0]), seen


@pytest.mark.parametrize("seed", [0, 1])
def test_naive_reference_gives_identical_episodes(seed):
    rec_fast, obs_fast = _episode(PackingEnv, seed)
    rec_naive, obs_naive = _episode(NaiveEnv, seed)
    assert rec_fast == rec_naive
    for a, b in zip(obs_fast, obs_naive, strict=True):
        for key in a:
            assert np.array_equal(a[key], b[key]), key


@pytest.mark.slow
def test_bench_quick_reports_every_config():
    from step_sim.packing import bench

    out = bench.run(argparse.Namespace(quick=True, seed=0, json=None))
    json.dumps(out)
    for pol in ("random", "reorient-space"):
        for k in ("1", "3", "5"):
            row = out["results"][pol][k]
            assert row["env"]["decisions"] == 300 and row["naive"]["decisions"] == 30
            assert row["speedup_vs_naive"] > 0
        for module in ("contact", "cem"):
            assert out[f"{module}_placement_buffer5"][pol]["decisions"] == 300
        for module in bench.WHOLE_BIN_PLACEMENTS:
            for k in ("3", "5"):
                n = 300 if module == "heuristic" else 30
                assert out["whole_bin"]["results"][module][pol][k]["decisions"] == n
    assert out["whole_bin"]["bin"] == [11, 14, 10]

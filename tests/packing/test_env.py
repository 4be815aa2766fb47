import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from hypothesis import given, settings
from hypothesis import strategies as st

from step_sim.errors import ConfigError, InvalidActionError, UnknownNameError
from step_sim.packing import ENV_ID, FACES, PackingEnv, placed_size, validate_record
from step_sim.packing.baselines import RandomPolicy
from step_sim.packing.reference import naive_propose

from .helpers import Voxels


def _run(env, seed, policy_seed=0):
    obs, _ = env.reset(seed=seed)
    pol = RandomPolicy()
    pol.reset(np.random.default_rng(policy_seed))
    rewards = []
    done = False
    while not done:
        obs, r, term, trunc, info = env.step(pol.act(env, obs, None))
        rewards.append(r)
        done = term or trunc
    return obs, np.array(rewards)


def test_check_env_passes():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the vector reward draws a "must be a float" warning
        check_env(PackingEnv(buffer_size=3))
        check_env(PackingEnv(buffer_size=2, faces=("top", "left")))
        check_env(gymnasium.make(ENV_ID, buffer_size=1).unwrapped)


def test_observation_layout_and_reward():
    env = PackingEnv(buffer_size=3, n_ems=20)
    obs, _ = env.reset(seed=1)
    assert obs["ems"].shape == (20, 6) and obs["ems"].dtype == np.float32
    assert obs["item_faces"].shape == (15, 7) and obs["time_costs"].shape == (15, 1)
    assert obs["action_mask"].dtype == np.int8 and obs["item_mask"].sum() == 15
    assert obs["ems_mask"].tolist() == [1] + [0] * 19
    assert obs["ems"][0].tolist() == [0, 0, 0, 10, 10, 10]
    for a in range(15):
        slot, fi = divmod(a, 5)
        item, face = env.buffer[slot], FACES[fi]
        row = obs["item_faces"][a]
        p = env.proposal(a)
        assert tuple(row[:3]) == p.size == placed_size(item.dims, face, p.rotated)
        assert tuple(row[3:6]) == p.position and row[6] == p.rotated
        assert obs["time_costs"][a, 0] == env.cost_model.time_cost(item, face)
    a = int(np.flatnonzero(obs["action_mask"])[3])
    item = env.buffer[a // 5]
    cost = env.time_cost(a)
    obs2, r, term, trunc, info = env.step(a)
    assert r.dtype == np.float32 and r.shape == (2,)
    assert r[0] == pytest.approx(item.volume / 1000)
    assert r[1] == pytest.approx(-cost / 7.0)
    assert info["placement"].item == item.id and info["time_cost"] == cost
    assert item not in env.buffer and env.buffer[-1].id == 3  # refilled at the end
    assert env.reward_space.shape == (2,)


def test_episode_ends_when_nothing_fits_and_record_validates():
    env = PackingEnv(buffer_size=2)
    obs, rewards = _run(env, seed=5)
    assert obs["action_mask"].sum() == 0
    rec = env.record("random", [0.5, 0.5])
    validate_record(rec)
    assert rec["utilization"] == pytest.approx(rewards[:, 0].sum(), abs=1e-5)
    assert rec["total_time"] == pytest.approx(-7 * rewards[:, 1].sum(), abs=1e-4)
    assert len(rec["items"]) == len(rec["placements"]) + 2
    with pytest.raises(InvalidActionError, match="masked"):
        env.step(0)


def test_same_seed_same_record_other_seed_differs():
    env = PackingEnv(buffer_size=3)
    _run(env, seed=7)
    a = env.record("random", [1, 0])
    _run(env, seed=7)
    b = env.record("random", [1, 0])
    _run(env, seed=8)
    c = env.record("random", [1, 0])
    assert a == b and a["items"] != c["items"]


def test_invalid_actions_raise_clearly():
    env = PackingEnv(buffer_size=1, faces=("top",))
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="out of range 0..4"):
        env.step(5)
    with pytest.raises(InvalidActionError, match="not an integer"):
        env.step("x")
    with pytest.raises(InvalidActionError, match="face 'front' is not allowed"):
        env.step(1)


def test_snapshot_restore_roundtrip():
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=2)
    snap = env.snapshot()
    rec0 = env.record("x", [1, 0])
    a = int(np.flatnonzero(obs["action_mask"])[0])
    first = env.step(a)
    for _ in range(3):
        env.step(int(np.flatnonzero(env.action_mask)[0]))
    env.restore(snap)
    assert env.record("x", [1, 0]) == rec0
    again = env.step(a)
    assert np.array_equal(first[1], again[1])
    for k in first[0]:
        assert np.array_equal(first[0][k], again[0][k])


def test_config_errors():
    with pytest.raises(UnknownNameError, match="unknown env option 'bufer'"):
        PackingEnv(bufer=3)
    with pytest.raises(ConfigError, match="buffer_size"):
        PackingEnv(buffer_size=0)
    with pytest.raises(UnknownNameError, match="unknown face 'up'"):
        PackingEnv(faces=("up",))
    with pytest.raises(UnknownNameError, match="placement module"):
        PackingEnv(placement="gopt")


def test_variability_env_and_reset_without_seed():
    env = PackingEnv(variable_share=0.5)
    env.reset()
    assert env.seed_value is not None
    assert max(max(it.dims) for it in env.buffer) <= 6


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 10_000), k=st.integers(1, 4), top_only=st.booleans())
def test_episodes_keep_invariants_and_end_only_when_nothing_fits(seed, k, top_only):
    faces = ("top",) if top_only else FACES
    env = PackingEnv(buffer_size=k, bin_size=(6, 6, 6), faces=faces, item_high=3)
    obs, _ = env.reset(seed=seed)
    vox = Voxels((6, 6, 6))
    pol = RandomPolicy()
    pol.reset(np.random.default_rng(seed))
    done = False
    while not done:
        a = pol.act(env, obs, None)
        obs, r, term, trunc, info = env.step(a)
        p = info["placement"]
        vox.add(p.size, p.position)
        assert env.bin.utilization == pytest.approx(vox.occ.mean())
        done = term or trunc
    assert term and not trunc
    for item in env.buffer:  # nothing left fits in any allowed face, by brute force
        for face in faces:
            assert naive_propose(env.bin, placed_size(item.dims, face)) is None
    validate_record(env.record("random", [1, 0]))


def test_table_cost_model_in_env(tmp_path):
    import json

    faces = {f: {str(c): {"mean": 2.0 + c + i} for c in range(3)} for i, f in enumerate(FACES)}
    path = tmp_path / "costs.json"
    path.write_text(json.dumps({"schema": "step-sim.costs/1", "units": "s", "faces": faces}))
    env = PackingEnv(buffer_size=2, cost_model=str(path))
    assert env.cost_model.name == "table" and env.cost_model.scale == 2.0 + 2 + 4
    obs, _ = env.reset(seed=0)
    a = int(np.flatnonzero(obs["action_mask"])[1])
    slot, fi = divmod(a, 5)
    want = 2.0 + env.buffer[slot].surfaces[FACES[fi]] + fi
    assert obs["time_costs"][a, 0] == pytest.approx(want)
    _, r, *_ = env.step(a)
    assert r[1] == pytest.approx(-want / 8.0)
    rec = env.record("x", [0, 1])
    assert rec["cost_model"]["name"] == "table"
    validate_record(rec)

"""The non-privileged lookahead (teacher see_next=False) and STEP + lookahead."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.packing.env import PackingEnv
from step_sim.packing.items import ItemSampler
from step_sim.rl.teacher import hide_arrival, teacher_scores

from .helpers import play_valid_episode


def _env_with_future(stream_seed: int) -> tuple[PackingEnv, dict]:
    """Same bin and buffer (seed 5, three steps in); the items after the buffer differ."""
    env = PackingEnv(buffer_size=3, n_ems=30, placement="contact")
    obs, _ = env.reset(seed=5)
    for _ in range(3):
        obs, *_ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    env.swap_sampler(ItemSampler(rng=np.random.default_rng(stream_seed)))
    return env, obs


def test_blind_lookahead_ignores_the_items_still_to_come():
    w = np.array([0.97, 0.03])
    blind = [teacher_scores(*_env_with_future(s), w, 2, 1.0, see_next=False) for s in range(6)]
    seen = [teacher_scores(*_env_with_future(s), w, 1, 1.0, see_next=True) for s in range(6)]
    for b in blind[1:]:
        np.testing.assert_array_equal(b, blind[0])
    # the privileged teacher does read the stream: some future changes its scores
    assert any(not np.array_equal(s, seen[0]) for s in seen[1:])


def test_hide_arrival_masks_the_newest_slot_only():
    env = PackingEnv(buffer_size=3, n_ems=30)
    obs, _ = env.reset(seed=1)
    obs, *_ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    hidden = hide_arrival(env, obs)
    assert hidden["action_mask"][10:15].sum() == 0
    np.testing.assert_array_equal(hidden["action_mask"][:10], obs["action_mask"][:10])
    assert obs["action_mask"][10:15].sum() > 0  # the original is untouched


def test_restricted_roots_score_only_those_actions():
    env = PackingEnv(buffer_size=3, n_ems=30)
    obs, _ = env.reset(seed=2)
    valid = np.flatnonzero(obs["action_mask"])
    roots = valid[:2]
    for h in (0, 1):
        full = teacher_scores(env, obs, np.array([0.9, 0.1]), h, see_next=False)
        part = teacher_scores(env, obs, np.array([0.9, 0.1]), h, see_next=False, actions=roots)
        np.testing.assert_allclose(part[roots], full[roots])
        assert np.isinf(np.delete(part, roots)).all()


@pytest.fixture(scope="module")
def search_policy():
    from step_sim.policies import make_policy

    return make_policy("step-search", buffer_size=3)


def test_step_search_with_one_root_is_the_network_greedy_action(search_policy):
    from step_sim.rl.search import StepSearchPolicy

    one = StepSearchPolicy(top=1, horizon=1)
    env = PackingEnv(buffer_size=3, n_ems=one.n_ems, faces=one.faces, placement="contact")
    obs, _ = env.reset(seed=4)
    w = np.array([0.95, 0.05])
    for _ in range(8):
        a = one.act(env, obs, w)
        assert a == one.net.act(env, obs, w)
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc:
            break


def test_registered_searchers_play_valid_episodes(search_policy):
    from step_sim.policies import make_policy

    for pol in (search_policy, make_policy("lookahead", buffer_size=3)):
        env = PackingEnv(buffer_size=3, n_ems=30, placement="contact")
        assert play_valid_episode(env, pol, seed=6)["utilization"] > 0.4


def test_step_search_rejects_bad_settings():
    from step_sim.rl.search import StepSearchPolicy

    with pytest.raises(ConfigError, match="top >= 1"):
        StepSearchPolicy(top=0)


def test_contact_weight_adds_side_contact_to_the_space_score():
    from step_sim.packing.placement import side_contact

    env = PackingEnv(buffer_size=3, n_ems=30, placement="contact")
    obs, _ = env.reset(seed=8)
    for _ in range(4):
        obs, *_ = env.step(int(np.flatnonzero(obs["action_mask"])[-1]))
    w = np.array([0.9, 0.1])
    plain = teacher_scores(env, obs, w, 0)
    with_contact = teacher_scores(env, obs, w, 0, contact_weight=3.0)
    valid = np.flatnonzero(obs["action_mask"])
    for a in valid:
        r = obs["item_faces"][a].astype(int)
        touch = side_contact(env.bin.heightmap, tuple(r[:3]), tuple(r[3:6]))
        assert with_contact[a] - plain[a] == pytest.approx(0.9 * 3.0 * touch / 1000.0)
    assert np.isinf(with_contact[obs["action_mask"] == 0]).all()


def test_the_key_teacher_picks_the_least_key_plus_priced_time():
    """With ``key_unit`` the teacher minimizes key + lambda * time over the faces, lambda =
    (w_time / w_space) * key_unit / scale; at w_space = 1 it is the placement's own order."""
    from step_sim.packing._linear_kernel import KEY_SCALE

    env = PackingEnv(buffer_size=1, n_ems=30, placement="cem")
    obs, _ = env.reset(seed=3)
    for _ in range(4):
        obs, *_ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    valid = np.flatnonzero(obs["action_mask"])
    keys, times = env.proposal_keys[valid] / KEY_SCALE, obs["time_costs"][valid, 0]
    for w in ((1.0, 0.0), (0.95, 0.05), (0.5, 0.5)):
        s = teacher_scores(env, obs, np.array(w), 0, key_unit=400.0)
        lam = w[1] / w[0] * 400.0 / env.cost_model.scale
        expected = -(keys + lam * times) * w[0] / 400.0
        np.testing.assert_allclose(s[valid], expected, rtol=1e-6)  # float32 costs
        assert np.isinf(np.delete(s, valid)).all()
    with pytest.raises(ConfigError, match="horizon must be 0"):
        teacher_scores(env, obs, np.array([0.9, 0.1]), 1, key_unit=400.0)

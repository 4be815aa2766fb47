import numpy as np
import pytest

from step_sim.errors import UnknownNameError
from step_sim.packing import FACES, PackingEnv, validate_record
from step_sim.packing.baselines import space_score
from step_sim.packing.metrics import summarize, table_row
from step_sim.policies import make_policy


def _play(name, k, seed, **kw):
    pol = make_policy(name, buffer_size=k, **kw)
    env = PackingEnv(buffer_size=k, faces=pol.faces)
    obs, _ = env.reset(seed=seed)
    pol.reset(np.random.default_rng(seed))
    done, chosen = False, []
    while not done:
        a = pol.act(env, obs, np.array([0.5, 0.5]))
        assert obs["action_mask"][a] == 1
        chosen.append((a, env.time_cost(a), space_score(env, a), obs["action_mask"].copy()))
        obs, _, term, trunc, _ = env.step(a)
        done = term or trunc
    rec = env.record(name, [0.5, 0.5])
    validate_record(rec)
    return env, rec, chosen


def test_top_face_space_only_top_faces():
    _, rec, chosen = _play("top-face-space", 3, 0)
    assert {p["face"] for p in rec["placements"]} == {"top"}
    for a, _, _, mask in chosen:
        top = [b for b in np.flatnonzero(mask) if b % 5 == 0]
        assert a in top


def test_reorient_space_principal_faces_and_best_score():
    env, rec, chosen = _play("reorient-space", 3, 1)
    assert {p["face"] for p in rec["placements"]} <= {"top", "front", "left"}
    # every choice is the lowest space score among the valid principal-face actions
    env.reset(seed=1)
    obs = env._obs()
    for a, _, _, _ in chosen:
        valid = [
            b
            for b in np.flatnonzero(obs["action_mask"])
            if FACES[b % 5] in ("top", "front", "left")
        ]
        assert space_score(env, a) == min(space_score(env, b) for b in valid)
        obs, *_ = env.step(a)


def test_reorient_time_picks_least_time():
    _, rec, chosen = _play("reorient-time", 3, 2)
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=2)
    for a, cost, _, _ in chosen:
        valid = np.flatnonzero(obs["action_mask"])
        assert cost == min(env.time_cost(int(b)) for b in valid)
        obs, *_ = env.step(a)


def test_random_is_seeded():
    _, r1, _ = _play("random", 2, 4)
    _, r2, _ = _play("random", 2, 4)
    assert r1 == r2


def test_mcts_runs_and_prefers_time_when_asked():
    pol = make_policy("mcts", simulations=8)
    assert pol.simulations == 8
    env = PackingEnv(buffer_size=2)
    utils, times = {}, {}
    for w in ((1.0, 0.0), (0.0, 1.0)):
        recs = []
        for seed in range(2):
            obs, _ = env.reset(seed=seed)
            pol.reset(np.random.default_rng(seed))
            done = False
            while not done:
                obs, _, term, trunc, _ = env.step(pol.act(env, obs, np.array(w)))
                done = term or trunc
            recs.append(env.record("mcts", w))
            validate_record(recs[-1])
        s = summarize(recs)
        utils[w], times[w] = s["util_mean"], s["time_mean"] / s["num"]
    # a pure time preference picks cheaper item-faces per placement than a pure space one
    assert times[(0.0, 1.0)] < times[(1.0, 0.0)]


def test_mcts_does_not_change_the_real_stream():
    env = PackingEnv(buffer_size=2)
    obs, _ = env.reset(seed=3)
    ref = PackingEnv(buffer_size=2)
    ref.reset(seed=3)
    pol = make_policy("mcts", simulations=5)
    a = pol.act(env, obs, np.array([0.5, 0.5]))
    env.step(a)
    ref.step(a)
    assert env.record("x", [1, 0]) == ref.record("x", [1, 0])


def test_unknown_policy_lists_names():
    with pytest.raises(UnknownNameError, match="unknown policy 'greedy'.*reorient-space"):
        make_policy("greedy")


def test_summarize_and_row():
    _, rec, _ = _play("reorient-space", 1, 0)
    s = summarize([rec, rec])
    assert s["util_std"] == 0.0 and s["util_mean"] == pytest.approx(100 * rec["utilization"])
    assert s["num"] == len(rec["placements"])
    assert s["top_pct"] + s["front_pct"] + s["back_pct"] + s["left_right_pct"] == pytest.approx(100)
    assert table_row("RS-1", s).startswith("| RS-1 | ")


@pytest.mark.parametrize(
    "name", ["random", "top-face-space", "reorient-space", "reorient-time", "mcts"]
)
def test_policies_work_through_gymnasium_make(name):
    import gymnasium

    from step_sim.packing import ENV_ID

    pol = make_policy(name, simulations=3)
    env = gymnasium.make(ENV_ID, buffer_size=2, faces=pol.faces)
    obs, _ = env.reset(seed=0)
    pol.reset(np.random.default_rng(0))
    for _ in range(3):
        obs, *_ = env.step(pol.act(env, obs, np.array([0.5, 0.5])))
    validate_record(env.unwrapped.record(name, [0.5, 0.5]))

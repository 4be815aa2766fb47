"""Tiny end-to-end training runs on the real packing env (seconds each)."""

import csv

import numpy as np
import pytest
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.configs import get_config
from step_sim.rl.overrides import apply_overrides
from step_sim.rl.train import Trainer

from .helpers import assert_resume_replays

pytest.importorskip("step_sim.packing.env")


def _rows(path):
    return list(csv.DictReader(open(path)))


def test_resume_is_exact(tmp_path):
    cfg = apply_overrides(get_config("tiny"), ["bc_updates=2", "ppo_updates=2"])
    a = Trainer(cfg, tmp_path / "a")
    a.run(progress=False)
    a.close()

    b = Trainer(cfg, tmp_path / "b")
    b.run(progress=False, stop_after=2)  # checkpoint at update 2, then "killed"
    b.train_one()  # work after the checkpoint that is lost
    b.close()
    c = Trainer(cfg, tmp_path / "b", resume=tmp_path / "b")
    assert c.update == 2
    c.run(progress=False)
    c.close()

    for k, v in a.net.state_dict().items():
        assert torch.equal(v, c.net.state_dict()[k]), k
    ra, rb = _rows(tmp_path / "a" / "log.csv"), _rows(tmp_path / "b" / "log.csv")
    drop = {"wall_s", "steps_per_s"}
    assert [{k: v for k, v in r.items() if k not in drop} for r in ra] == [
        {k: v for k, v in r.items() if k not in drop} for r in rb
    ]


def test_resume_rejects_other_model(tmp_path):
    cfg = get_config("tiny")
    cfg.ppo_updates = 2
    t = Trainer(cfg, tmp_path)
    t.run(progress=False)
    t.close()
    other = apply_overrides(get_config("tiny"), ["model.d_model=32"])
    with pytest.raises(CheckpointError, match="model"):
        Trainer(other, tmp_path / "x", resume=tmp_path)


def test_subprocess_workers_match_inprocess(tmp_path):
    cfg = apply_overrides(get_config("tiny"), ["ppo_updates=2"])
    a = Trainer(cfg, tmp_path / "a")
    a.run(progress=False)
    a.close()
    cfg.workers = 2
    b = Trainer(cfg, tmp_path / "b")
    b.run(progress=False)
    b.close()
    for k, v in a.net.state_dict().items():
        assert torch.equal(v, b.net.state_dict()[k]), k


def _random_per_item_time(kw, episodes, seed):
    from step_sim.packing.env import PackingEnv
    from step_sim.seeds import episode_seeds

    env, rng, out = PackingEnv(**kw), np.random.default_rng(seed), []
    for s in episode_seeds(seed, episodes):
        obs, _ = env.reset(seed=s.env)
        n = t = 0
        while obs["action_mask"].any():
            obs, _, term, trunc, info = env.step(
                int(rng.choice(np.flatnonzero(obs["action_mask"])))
            )
            n, t = n + 1, t + info["time_cost"]
            if term or trunc:
                break
        out.append(t / max(n, 1))
    return float(np.mean(out))


def test_tiny_ppo_beats_random_on_time_only(tmp_path):
    """Trivial setting: w = (0, 1), the time cost is in the observation; PPO must learn to
    pick cheap item-faces (per-item time well below a uniformly random policy's)."""
    from step_sim.rl.evaluate import evaluate_network
    from step_sim.rl.vec_env import env_kwargs

    cfg = apply_overrides(
        get_config("tiny"),
        ["ppo_updates=40", "lr=0.003", "fixed_preference=0,1", "num_envs=8",
         "rollout_steps=4", "batch_size=32", "entropy_coef=0.0"],
    )  # fmt: skip
    tr = Trainer(cfg, tmp_path)
    tr.run(progress=False)
    tr.close()
    kw = env_kwargs(cfg)
    recs = evaluate_network(tr.net.eval(), kw, np.array([[0.0, 1.0]]), 10, seed=123)[0]
    trained = float(np.mean([r["total_time"] / max(1, len(r["placements"])) for r in recs]))
    random = _random_per_item_time(kw, 10, 123)
    assert trained < 0.8 * random, (trained, random)


def test_resume_with_restarted_episodes(tmp_path):
    cfg = apply_overrides(get_config("tiny"), ["ppo_updates=3"])
    t = Trainer(cfg, tmp_path)
    t.run(progress=False, stop_after=2)
    t.close()
    r = Trainer(cfg, tmp_path, resume=tmp_path, restart_episodes=True)
    assert r.update == 2 and r.episodes == t.episodes
    r.run(progress=False)
    r.close()
    assert r.update == 3


def _trained_source(tmp_path) -> Trainer:
    """A one-update tiny run in ``tmp_path / 'a'`` to start other runs from."""
    a = Trainer(apply_overrides(get_config("tiny"), ["ppo_updates=1"]), tmp_path / "a")
    a.run(progress=False)
    a.close()
    return a


def test_init_checkpoint_and_placement(tmp_path):
    a = _trained_source(tmp_path)
    cfg = apply_overrides(
        get_config("tiny"),
        ["placement=contact", f"init_checkpoint={tmp_path / 'a' / 'policy.pt'}"],
    )
    b = Trainer(cfg, tmp_path / "b")
    assert all(env.placement.name == "contact" for env in b.vec.groups[0].envs)
    for k, v in a.net.state_dict().items():  # started from a's weights, not random ones
        assert torch.equal(v, b.net.state_dict()[k]), k
    b.close()
    cfg.model.d_model = 32
    with pytest.raises(CheckpointError, match="model"):
        Trainer(cfg, tmp_path / "c")


def test_keep_every_writes_snapshots(tmp_path):
    cfg = apply_overrides(get_config("tiny"), ["ppo_updates=4", "keep_every=2"])
    t = Trainer(cfg, tmp_path)
    t.run(progress=False)
    t.close()
    assert sorted(p.name for p in tmp_path.glob("policy_*.pt")) == [
        "policy_00002.pt",
        "policy_00004.pt",
    ]


def test_face_feature_run_starts_from_a_plain_checkpoint(tmp_path):
    """Widening: the new run computes exactly the old network's outputs at update 0, and
    then trains the face-feature columns."""
    import numpy as np

    from step_sim.rl.features import obs_to_tensors, stack_obs

    a = _trained_source(tmp_path)
    cfg = apply_overrides(
        get_config("tiny"),
        ["ppo_updates=2", f"init_checkpoint={tmp_path / 'a' / 'policy.pt'}"],
    )
    cfg.model.face_features = 2
    b = Trainer(cfg, tmp_path / "b")
    obs = b.obs
    assert all("face_features" in o for o in obs)
    batch = obs_to_tensors(stack_obs(obs), np.full((len(obs), 2), 0.5))
    with torch.no_grad():
        plain = {k: v for k, v in batch.items() if k != "face_features"}
        la, va = a.net(plain)
        lb, vb = b.net(batch)
    assert torch.allclose(la, lb) and torch.allclose(va, vb)
    b.run(progress=False)
    b.close()
    assert b.net.item_embed[0].weight[:, 7:].abs().sum() > 0


def test_sgd_and_rollout_threads_apply_where_they_say_and_resume_exactly(tmp_path, monkeypatch):
    from step_sim.rl import train as train_mod

    cfg = apply_overrides(
        get_config("tiny"), ["bc_updates=1", "ppo_updates=1", "sgd_threads=2", "rollout_threads=3"]
    )
    seen, acting = [], set()
    for name in ("bc_update", "ppo_update"):
        inner = getattr(train_mod, name)

        def spy(*a, _inner=inner, **k):
            seen.append(torch.get_num_threads())
            return _inner(*a, **k)

        monkeypatch.setattr(train_mod, name, spy)
    policy = Trainer._policy

    def acting_spy(self, *a):
        acting.add(torch.get_num_threads())
        return policy(self, *a)

    monkeypatch.setattr(Trainer, "_policy", acting_spy)
    a = Trainer(cfg, tmp_path / "a")
    a.run(progress=False)
    a.close()
    assert seen == [2, 2] and acting == {3} and torch.get_num_threads() == 1
    assert_resume_replays(cfg, a, tmp_path / "b", stop_after=1)


def test_a_failure_after_the_workers_started_stops_them(tmp_path, monkeypatch):
    """Trainer.__init__ starts the env backend, then resets and restores it; if that
    fails (a checkpoint that does not match, a Ctrl-C) the backend is closed, not leaked."""
    from step_sim.rl.vec_env import VecEnv

    cfg = apply_overrides(get_config("tiny"), ["ppo_updates=1"])
    t = Trainer(cfg, tmp_path / "a")
    t.run(progress=False)
    t.close()
    closed = []

    def make_vec(*args):
        vec = VecEnv(*args)
        inner = vec.close
        vec.close = lambda: (closed.append(True), inner())
        return vec

    def fail(self, data, path):
        raise CheckpointError("does not match this run")

    monkeypatch.setattr(Trainer, "_restore", fail)
    with pytest.raises(CheckpointError, match="does not match"):
        Trainer(cfg, tmp_path / "b", resume=tmp_path / "a", make_vec=make_vec)
    assert closed == [True]

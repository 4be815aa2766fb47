"""The placement learner through the one training command: seeded, resumable, and
configured by the same --set parser as STEP."""

from __future__ import annotations

import torch

from step_sim.cli import main

TINY = ["--set", "bc_episodes=3", "--set", "bc_epochs=1", "--set", "ppo_updates=2",
        "--set", "n_envs=2", "--set", "rollout=4", "--set", "eval_episodes=2",
        "--set", "eval_every=2", "--set", "minibatch=8", "--set", "save_every=1"]  # fmt: skip


def _weights(path):
    return torch.load(path / "last.pt", weights_only=True)["model"]


def _train(out, *extra):
    return main(["train", "--config", "gopt-placement", "--out", str(out), *TINY, *extra])


def test_same_seed_same_weights_and_resume(tmp_path):
    assert _train(tmp_path / "a") == 0
    assert _train(tmp_path / "b") == 0
    a, b = _weights(tmp_path / "a"), _weights(tmp_path / "b")
    assert all(torch.equal(a[k], b[k]) for k in a)
    # a finished run is refused without --resume; resuming it past its end changes nothing
    assert _train(tmp_path / "a") == 2
    assert _train(tmp_path / "a", "--resume", str(tmp_path / "a")) == 0
    c = _weights(tmp_path / "a")
    assert all(torch.equal(a[k], c[k]) for k in a)


def test_bad_options_are_one_line_errors(tmp_path, capsys):
    assert _train(tmp_path / "x", "--set", "nope=1") == 2
    assert "unknown config key 'nope'" in capsys.readouterr().err
    assert _train(tmp_path / "x", "--set", "model=3") == 2
    assert main(["train", "--config", "gopt-nope", "--out", str(tmp_path / "y")]) == 2
    assert "gopt-placement" in capsys.readouterr().err  # the allowed names include both learners


def test_resume_continues_the_counters_and_the_log(tmp_path):
    import csv

    assert _train(tmp_path / "a") == 0  # ppo_updates=2
    more = ["--set", "ppo_updates=4", "--resume", str(tmp_path / "a")]
    assert _train(tmp_path / "a", *more) == 0
    state = torch.load(tmp_path / "a" / "last.pt", weights_only=True)["state"]
    assert state["update"] == 4 and state["cpu_minutes"] > 0
    with open(tmp_path / "a" / "log.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert [r["update"] for r in rows] == ["0", "2", "4"]
    assert [r["samples"] for r in rows[1:]] == ["16", "32"]  # n_envs 2 x rollout 4 per update


def test_bin_size_comes_from_the_config():
    import numpy as np

    from step_sim.rl.gopt_configs import GoptTrainConfig
    from step_sim.rl.gopt_train import _Rollout, collect_bc

    cfg = GoptTrainConfig(bin_size=(6, 7, 8), bc_episodes=2, n_envs=2)
    roll = _Rollout(cfg, np.random.default_rng(0))
    assert [env.bin.size for env in roll.envs] == [(6, 7, 8)] * 2
    data, _ = collect_bc(cfg, np.random.default_rng(0))
    assert data
    for c, a, _ in data:
        e, k = divmod(a, 8)
        x, y, z = c.positions[e, k]
        sx, sy, sz = c.sizes[k % 2]
        assert x + sx <= 6 and y + sy <= 7 and z + sz <= 8
        assert c.ems[e, :6].max() <= 1.0  # features scale by the configured bin's largest side


def test_ppo_settings_read_the_config_fields():
    from step_sim.rl.gopt_configs import GoptTrainConfig
    from step_sim.rl.gopt_train import ppo_settings

    cfg = GoptTrainConfig(clip=0.1, epochs=3, minibatch=16, lam=0.9, max_grad_norm=2.0)
    s = ppo_settings(cfg)
    assert (s.clip, s.epochs, s.batch_size, s.lam, s.max_grad_norm) == (0.1, 3, 16, 0.9, 2.0)
    assert (s.value_coef, s.entropy_coef, s.gamma) == (cfg.value_coef, cfg.entropy_coef, 1.0)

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

"""Tiny end-to-end training runs on the real packing env (seconds each)."""

import csv

import pytest
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.configs import apply_overrides, get_config
from step_sim.rl.train import Trainer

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

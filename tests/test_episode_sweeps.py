"""A step spec's run at many preferences and its Pareto files (step_sim/episode_sweeps.py)."""

import numpy as np
import pytest

from step_sim.episodes import EpisodeSpec
from step_sim.errors import ConfigError

CHECKPOINTS = "assets/checkpoints/"


def test_play_preferences_batches_the_network_on_the_specs_env():
    from step_sim.episode_sweeps import play_preferences
    from step_sim.rl.checkpoint import load_network
    from step_sim.rl.evaluate import evaluate_network

    ck = CHECKPOINTS + "step_k5.pt"
    spec = EpisodeSpec(policy="step", checkpoint=ck, buffer_size=3, seed=3, placement="cem")
    prefs = [(1.0, 0.0), (0.2, 0.8)]
    recs = play_preferences(spec, prefs, 2)
    # what the spec's env options amount to for this checkpoint, written out
    net, data = load_network(ck)
    env = {"buffer_size": 3, "n_ems": data["config"]["n_ems"],
           "faces": tuple(data["config"]["faces"]), "placement": "cem"}  # fmt: skip
    assert recs == evaluate_network(net, env, np.asarray(prefs), 2, seed=3)
    assert recs[0][0]["env"]["placement"] == "cem" and recs[0][0]["policy"] == "step"
    with pytest.raises(ConfigError, match="policy 'step'"):
        play_preferences(EpisodeSpec(policy="reorient-space"), prefs, 1)
    with pytest.raises(ConfigError, match="index 1"):
        play_preferences(EpisodeSpec(policy="step", checkpoint=ck, index=1), prefs, 1)


def test_pareto_sweep_writes_every_episode_and_the_interval(tmp_path):
    import json

    import torch

    from step_sim.episode_sweeps import pareto_sweep
    from step_sim.rl.checkpoint import save_checkpoint
    from step_sim.rl.configs import get_config
    from step_sim.rl.networks import StepNet
    from step_sim.rl.pareto import hypervolume
    from step_sim.rl.sweep import EPISODES_FILE
    from step_sim.rl.train_config import config_to_dict

    cfg = get_config("tiny")
    torch.manual_seed(0)
    ck = save_checkpoint(tmp_path / "t.pt", {"config": config_to_dict(cfg),
                                             "model": StepNet(cfg.model).state_dict()})  # fmt: skip
    spec = EpisodeSpec(policy="step", checkpoint=str(ck), buffer_size=1, seed=5)
    res = pareto_sweep(spec, 4, tmp_path / "sweep", points=2)
    saved = json.loads((tmp_path / "sweep" / EPISODES_FILE).read_text())
    util, time = np.array(saved["utilization"]), np.array(saved["total_time"])
    assert saved["w_space"] == [0.0, 1.0] and util.shape == time.shape == (2, 4)
    assert res["hypervolume"] == pytest.approx(hypervolume(util.mean(1), time.mean(1)))
    assert res["hypervolume_low"] <= res["hypervolume"] <= res["hypervolume_high"]
    on_disk = json.loads((tmp_path / "sweep" / "hypervolume.json").read_text())
    assert on_disk["hypervolume_high"] == res["hypervolume_high"]
    assert (on_disk["checkpoint"], on_disk["buffer"], on_disk["seed"]) == (str(ck), 1, 5)
    assert on_disk["placement"] == cfg.placement and on_disk["episodes"] == 4
    with pytest.raises(ConfigError, match="points >= 2"):
        pareto_sweep(spec, 4, tmp_path / "sweep", points=1)

"""`step-sim bench policy`'s arithmetic (step_sim/rl/bench.py): the network's work per sample."""

import torch

from step_sim.rl.bench import _env_obs, matmul_gflop_per_s, model_mflop
from step_sim.rl.configs import get_config
from step_sim.rl.networks import StepNet


def test_model_mflop_counts_more_work_backward_and_for_a_wider_network():
    obs = _env_obs(8, 3, 10, 0)
    cfg = get_config("tiny")
    torch.manual_seed(0)
    small = model_mflop(StepNet(cfg.model), obs)
    assert 0 < small["forward"] < small["forward_backward"] <= 3.5 * small["forward"]
    cfg.model.d_model *= 2
    wide = model_mflop(StepNet(cfg.model), obs)
    assert wide["forward"] > 2 * small["forward"]


def test_the_matmul_ceiling_is_a_positive_rate():
    assert matmul_gflop_per_s(n=64, seconds=0.05) > 0

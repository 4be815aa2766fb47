"""The placement learner's config type and named runs (rl/gopt_configs.py)."""

import dataclasses

from step_sim.rl.gopt_configs import CONFIGS, GoptTrainConfig


def test_named_configs_and_the_default_bin():
    assert GoptTrainConfig().bin_size == (10, 10, 10)
    assert CONFIGS["gopt-var1"]().faces == "top,front,left"
    for make in CONFIGS.values():  # plain data in the checkpoint's train_config
        cfg = make()
        assert dataclasses.asdict(cfg)["bin_size"] == (10, 10, 10)

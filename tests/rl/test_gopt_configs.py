"""Configs of the placement learner (rl/gopt_configs.py)."""

import dataclasses

from step_sim.rl.gopt_configs import CONFIGS, GoptTrainConfig, ppo_settings


def test_ppo_settings_read_the_config_fields():
    cfg = GoptTrainConfig(clip=0.1, epochs=3, minibatch=16, lam=0.9, max_grad_norm=2.0)
    s = ppo_settings(cfg)
    assert (s.clip, s.epochs, s.batch_size, s.lam, s.max_grad_norm) == (0.1, 3, 16, 0.9, 2.0)
    assert (s.value_coef, s.entropy_coef, s.gamma) == (cfg.value_coef, cfg.entropy_coef, 1.0)


def test_named_configs_and_the_default_bin():
    assert GoptTrainConfig().bin_size == (10, 10, 10)
    assert CONFIGS["gopt-var1"]().faces == "top,front,left"
    for make in CONFIGS.values():  # plain data in the checkpoint's train_config
        cfg = make()
        assert dataclasses.asdict(cfg)["bin_size"] == (10, 10, 10)

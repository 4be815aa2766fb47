import pytest

from step_sim.errors import ConfigError, UnknownNameError
from step_sim.rl.configs import CONFIGS, get_config
from step_sim.rl.overrides import apply_overrides
from step_sim.rl.train_config import config_from_dict, config_to_dict


def test_every_config_round_trips():
    for name in CONFIGS:
        cfg = get_config(name)
        assert config_from_dict(config_to_dict(cfg)) == cfg


def test_paper_config_matches_paper():
    cfg = get_config("paper")
    assert (cfg.model.d_model, cfg.model.n_blocks, cfg.n_ems) == (128, 3, 80)
    assert (cfg.batch_size, cfg.rollout_steps, cfg.gae_lambda, cfg.gamma) == (128, 3, 0.97, 1.0)
    assert (cfg.lr, cfg.value_coef, cfg.entropy_coef, cfg.clip) == (3e-5, 0.5, 0.001, 0.3)


def test_overrides():
    cfg = apply_overrides(get_config("tiny"), ["lr=0.01", "model.d_model=32", "faces=top,front"])
    assert cfg.lr == 0.01 and cfg.model.d_model == 32 and cfg.faces == ("top", "front")
    cfg = apply_overrides(cfg, ["fixed_preference=0.9,0.1"])
    assert cfg.fixed_preference == (0.9, 0.1)
    cfg = apply_overrides(get_config("step-contact"), ["init_checkpoint=none"])
    assert cfg.init_checkpoint is None
    cfg = apply_overrides(cfg, ["init_checkpoint=runs/x/policy.pt"])
    assert cfg.init_checkpoint == "runs/x/policy.pt"


def test_bad_overrides():
    with pytest.raises(UnknownNameError, match="allowed"):
        apply_overrides(get_config("tiny"), ["nope=1"])
    with pytest.raises(ConfigError):
        apply_overrides(get_config("tiny"), ["lr=fast"])
    with pytest.raises(ConfigError):
        apply_overrides(get_config("tiny"), ["lr"])
    with pytest.raises(UnknownNameError):
        get_config("nope")


def test_every_config_init_checkpoint_is_shipped():
    """A config that starts from weights must name a checkpoint the repository carries."""
    from pathlib import Path

    from step_sim.rl.configs import CONFIGS

    root = Path(__file__).resolve().parents[2]
    for name in CONFIGS:
        init = get_config(name).init_checkpoint
        if init is not None:
            assert (root / init).is_file(), f"config {name}: {init} is not in the repository"


def test_a_training_env_plays_its_configs_end_rule():
    from step_sim.packing import PackingEnv
    from step_sim.rl.configs import get_config
    from step_sim.rl.vec_env import env_kwargs

    cfg = get_config("step-moppo-head-k3")
    env = PackingEnv(**env_kwargs(cfg))
    assert env.config.end_rule.value == "head-fits-nowhere" and env.k == 3
    assert PackingEnv(**env_kwargs(get_config("tiny"))).config.end_rule.value == "none-fits"

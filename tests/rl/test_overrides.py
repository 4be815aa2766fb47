"""The one --set parser of both learners' configs (rl/overrides.py)."""

import pytest

from step_sim.errors import ConfigError, UnknownNameError
from step_sim.rl.configs import get_config
from step_sim.rl.gopt_configs import GoptTrainConfig
from step_sim.rl.overrides import allowed_keys, apply_overrides


@pytest.mark.parametrize("make", [lambda: get_config("tiny"), GoptTrainConfig])
def test_unknown_key_names_it_and_lists_every_allowed_key(make):
    cfg = make()
    for bad in ("nope=1", "model.nope=1", "model=3"):
        with pytest.raises(UnknownNameError) as err:
            apply_overrides(cfg, [bad])
        msg = str(err.value)
        assert f"unknown config key {bad.split('=')[0]!r}" in msg
        assert msg.endswith("allowed: " + ", ".join(sorted(allowed_keys(cfg))))
    assert "seed" in allowed_keys(cfg) and "model" not in allowed_keys(cfg)
    assert any(k.startswith("model.") for k in allowed_keys(cfg))


def test_values_take_the_field_type():
    cfg = apply_overrides(
        GoptTrainConfig(), ["bin_size=12,10,8", "lr=0.01", "model.d=32", "faces=top,front"]
    )
    assert cfg.bin_size == (12, 10, 8) and all(type(v) is int for v in cfg.bin_size)
    assert (cfg.lr, cfg.model.d, cfg.faces) == (0.01, 32, "top,front")
    cfg = apply_overrides(get_config("tiny"), ["teacher_see_next=false", "fixed_preference=1,0"])
    assert cfg.teacher_see_next is False and cfg.fixed_preference == (1.0, 0.0)


@pytest.mark.parametrize("item", ["lr", "lr=fast", "teacher_see_next=maybe", "n_ems=1.5"])
def test_malformed_items_and_values_are_config_errors(item):
    with pytest.raises(ConfigError, match="--set"):
        apply_overrides(get_config("tiny"), [item])


def test_a_key_the_placement_config_derives_is_refused_with_its_source():
    from step_sim.rl.gopt_configs import GoptTrainConfig
    from step_sim.rl.overrides import allowed_keys, apply_overrides

    cfg = GoptTrainConfig()
    with pytest.raises(ConfigError, match=r"model\.faces: derived from 'faces' \(now 'top'\)"):
        apply_overrides(cfg, ["model.faces=3"])
    assert "model.faces" not in allowed_keys(cfg) and "faces" in allowed_keys(cfg)
    apply_overrides(cfg, ["faces=top,front,left"])
    assert cfg.faces == "top,front,left"


def test_a_config_without_a_network_has_no_model_keys():
    from step_sim.packing.placement_cem import CemConfig

    cfg = apply_overrides(CemConfig(), ["start=w.json", "bin_size=8,8,6", "noise=0"])
    assert (cfg.start, cfg.bin_size, cfg.noise) == ("w.json", (8, 8, 6), 0.0)
    assert not any(k.startswith("model.") for k in allowed_keys(cfg))
    with pytest.raises(UnknownNameError, match="unknown config key 'model.d'"):
        apply_overrides(cfg, ["model.d=3"])

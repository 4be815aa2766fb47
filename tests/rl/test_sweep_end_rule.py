"""A sweep's end rule on disk (issue 35): ``rl.sweep.write_sweep`` names a rule other than
``none-fits`` in hypervolume.json, and the experiments' sweep helpers
(``experiments/common.py``) name, find and check sweeps by it."""

import importlib.util
import json
from pathlib import Path

import pytest

from step_sim.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]


def _common():
    spec = importlib.util.spec_from_file_location(
        "experiments_common_under_test", ROOT / "experiments" / "common.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _tiny_checkpoint(path: Path) -> Path:
    import torch

    from step_sim.rl.checkpoint import save_checkpoint
    from step_sim.rl.configs import get_config
    from step_sim.rl.networks import StepNet
    from step_sim.rl.train_config import config_to_dict

    cfg = get_config("tiny")
    torch.manual_seed(0)
    return save_checkpoint(path, {"config": config_to_dict(cfg),
                                  "model": StepNet(cfg.model).state_dict()})  # fmt: skip


def test_a_sweep_names_its_end_rule_unless_none_fits(tmp_path):
    common = _common()
    ck = _tiny_checkpoint(tmp_path / "t.pt")
    head = common.sweep_checkpoint(ck, 3, 2, tmp_path / "head", seed=1, points=2,
                                   end_rule="head-fits-nowhere")  # fmt: skip
    plain = common.sweep_checkpoint(ck, 3, 2, tmp_path / "plain", seed=1, points=2)
    on_disk = json.loads((tmp_path / "head" / "hypervolume.json").read_text())
    assert head["end_rule"] == on_disk["end_rule"] == "head-fits-nowhere"
    assert "end_rule" not in plain  # sweeps made before the option keep their bytes
    assert common.read_sweep(tmp_path / "head", end_rule="head-fits-nowhere")["hv"] == on_disk
    assert common.read_sweep(tmp_path / "plain", end_rule="none-fits")["hv"] == plain
    with pytest.raises(ConfigError, match="head-fits-nowhere, not none-fits"):
        common.read_sweep(tmp_path / "head", end_rule="none-fits")
    with pytest.raises(ConfigError, match="none-fits, not head-fits-nowhere"):
        common.read_sweep(tmp_path / "plain", end_rule="head-fits-nowhere")


def test_the_rule_suffix_keeps_the_none_fits_names():
    common = _common()
    assert common.PAPER_END_RULE == "head-fits-nowhere"
    assert common.sweep_suffix(None, 0) == common.sweep_suffix(None, 0, "none-fits") == ""
    assert common.sweep_suffix("cem-fits", 2) == "_cem-fits_s2"
    assert common.sweep_suffix("cem-fits", 2, "head-fits-nowhere") == "_cem-fits_head_s2"
    assert common.sweep_suffix(None, 0, "head-fits-nowhere") == "_head"
    assert common.rule_note("none-fits", "x") == "" and common.rule_note("head-fits-nowhere", "x")
    with pytest.raises(ConfigError, match="end rule"):
        common.rule_suffix("any-fits")


def test_the_scripts_default_to_the_paper_rule():
    common = _common()
    p = common.parser("doc")
    common.add_end_rule(p)
    assert p.parse_args([]).end_rule == "head-fits-nowhere"
    assert p.parse_args(["--end-rule", "none-fits"]).end_rule == "none-fits"
    with pytest.raises(SystemExit):
        p.parse_args(["--end-rule", "any-fits"])

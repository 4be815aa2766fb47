"""`step-sim train`: one config builder and one --set parser for both learners."""

import argparse

import pytest

from step_sim.commands.train import build_config
from step_sim.errors import UnknownNameError
from step_sim.packing.placement_cem import CemConfig
from step_sim.rl.gopt_configs import GoptTrainConfig
from step_sim.rl.train_config import TrainConfig


def _args(config, *sets, resume=None):
    return argparse.Namespace(config=config, set=list(sets), resume=resume)


def test_both_learners_go_through_the_same_parser():
    step = build_config(_args("tiny", "lr=0.5", "model.d_model=8"))
    assert isinstance(step, TrainConfig) and (step.lr, step.model.d_model) == (0.5, 8)
    gopt = build_config(_args("gopt-var1", "lr=0.5", "bin_size=8,8,6"))
    assert isinstance(gopt, GoptTrainConfig) and (gopt.lr, gopt.bin_size) == (0.5, (8, 8, 6))
    assert gopt.faces == "top,front,left"  # the named config, then the overrides
    cem = build_config(_args("placement-cem", "population=12", "noise=0.1"))
    assert isinstance(cem, CemConfig) and (cem.population, cem.noise) == (12, 0.1)


@pytest.mark.parametrize(
    ("config", "listed"),
    [("tiny", "model.d_model"), ("gopt-placement", "bin_size"), ("placement-cem", "elites")],
)
def test_an_unknown_key_lists_that_learners_keys(config, listed):
    with pytest.raises(UnknownNameError, match=f"unknown config key 'nope'; allowed: .*{listed}"):
        build_config(_args(config, "nope=1"))


@pytest.mark.parametrize(("config", "learner"),
                         [("gopt-placement", "the placement learner"), ("placement-cem", "the CEM")])  # fmt: skip
def test_the_in_place_learners_refuse_a_resume_folder_other_than_out(tmp_path, config, learner):
    from pathlib import Path

    from step_sim.commands.train import start_in_place
    from step_sim.errors import ConfigError

    args = argparse.Namespace(config=config, set=[], resume=Path(tmp_path / "a"),
                              out=Path(tmp_path / "b"), overwrite=False)  # fmt: skip
    with pytest.raises(ConfigError, match=f"{learner} resumes in place"):
        start_in_place(args, learner)
    assert not (tmp_path / "b").exists()

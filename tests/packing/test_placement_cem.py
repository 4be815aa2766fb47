"""The CEM tuner of the linear placement: it learns, resumes exactly, refuses bad input."""

import json

import numpy as np
import pytest

from step_sim.errors import CheckpointError, ConfigError
from step_sim.packing._linear_kernel import N_FEATURES
from step_sim.packing.placement_cem import (
    _TRAIN_TAG,
    _VALIDATION_TAG,
    START,
    CemConfig,
    stream_seeds,
    streams,
    tune,
    utilizations,
)
from step_sim.packing.placement_linear import load_weights
from step_sim.seeds import episode_seeds

TINY = dict(generations=3, population=6, elites=2, episodes=4, validation_episodes=4,
            validate_every=1)  # fmt: skip


def _state(folder):
    s = json.loads((folder / "state.json").read_text())
    for row in s["history"]:
        row.pop("cpu_minutes")
    s.pop("cpu_minutes")
    return s


def test_a_killed_run_resumes_to_the_uninterrupted_result(tmp_path):
    whole = tune(CemConfig(**TINY), tmp_path / "whole")
    tune(CemConfig(**TINY), tmp_path / "cut", stop_after=1)
    assert len(_state(tmp_path / "cut")["history"]) == 1
    resumed = tune(CemConfig(**TINY), tmp_path / "cut", resume=True)
    assert _state(tmp_path / "whole") == _state(tmp_path / "cut")
    assert load_weights(whole).weights == load_weights(resumed).weights
    log = (tmp_path / "cut" / "log.csv").read_text().splitlines()
    assert log[0].startswith("generation,") and len(log) == 4


def test_the_result_is_the_best_validated_mean(tmp_path):
    path = tune(CemConfig(**TINY), tmp_path)
    state = json.loads((tmp_path / "state.json").read_text())
    vals = [r["validation_util"] for r in state["history"]]
    w = load_weights(path)
    assert w.provenance["validation_util"] == pytest.approx(max(vals))
    cfg = CemConfig(**TINY)
    val = streams(cfg, stream_seeds(cfg, _VALIDATION_TAG, cfg.validation_episodes))
    assert utilizations(cfg, val, w.array()).mean() * 100 == pytest.approx(max(vals), abs=1e-3)


def test_a_few_generations_beat_the_starting_weights():
    """The learning signal is real: CEM's mean after 4 generations packs more than START
    on 48 held-out streams (measured: about 67 % to 71 %)."""
    cfg = CemConfig(generations=4, population=16, elites=4, episodes=24, validation_episodes=48,
                    validate_every=4)  # fmt: skip
    import tempfile
    from pathlib import Path

    with tempfile.TemporaryDirectory() as d:
        w = load_weights(tune(cfg, Path(d))).array()
    held = streams(cfg, [s.env for s in episode_seeds(11, 48)])
    u = utilizations(cfg, held, np.stack([START, w])).mean(axis=1)
    assert u[1] > u[0] + 0.01


def test_resuming_with_another_config_is_refused(tmp_path):
    tune(CemConfig(**TINY), tmp_path, stop_after=1)
    with pytest.raises(CheckpointError, match="another config"):
        tune(CemConfig(**(TINY | {"noise": 0.1})), tmp_path, resume=True)


def test_training_and_validation_streams_are_not_evaluation_streams():
    cfg = CemConfig()
    train = set(stream_seeds(cfg, _TRAIN_TAG, 5000))
    val = set(stream_seeds(cfg, _VALIDATION_TAG, cfg.validation_episodes))
    evaluation = {s.env for seed in (0, 1, 2) for s in episode_seeds(seed, 100)}
    assert not (train & val) and not (train | val) & evaluation
    # consecutive generations draw fresh streams
    assert stream_seeds(cfg, _TRAIN_TAG, 4, 4) == stream_seeds(cfg, _TRAIN_TAG, 8)[4:]


@pytest.mark.parametrize(
    ("change", "message"),
    [({"elites": 7, "population": 6}, "elites=7 must be <= population=6"),
     ({"episodes": 0}, "episodes=0 must be >= 1"),
     ({"init_std": 0.0}, "init_std=0.0 must be > 0")],
)  # fmt: skip
def test_bad_configs_fail_before_work(tmp_path, change, message):
    with pytest.raises(ConfigError, match=message):
        tune(CemConfig(**(TINY | change)), tmp_path)
    assert not (tmp_path / "state.json").exists()


def test_a_stream_too_short_to_end_an_episode_is_an_error():
    cfg = CemConfig(stream_items=3)
    items = streams(cfg, [1, 2])
    with pytest.raises(ConfigError, match="stream_items=3 is too short"):
        utilizations(cfg, items, np.zeros(N_FEATURES))


def test_a_refinement_starts_at_a_weights_file_and_a_bad_one_fails_first(tmp_path):
    from step_sim.errors import RecordError
    from step_sim.packing.placement_linear import PlacementWeights

    start = PlacementWeights(tuple(np.linspace(-1, 1, N_FEATURES))).save(tmp_path / "w.json")
    out = tune(CemConfig(**TINY, start=str(start)), tmp_path / "run", stop_after=0)
    assert load_weights(out).weights == load_weights(start).weights
    with pytest.raises(RecordError, match="does not exist"):
        tune(CemConfig(**TINY, start=str(tmp_path / "missing.json")), tmp_path / "run2")
    assert not (tmp_path / "run2").exists()


def test_the_time_rule_prices_each_placed_size_and_packs_otherwise():
    """reorient-time streams carry the least assigned cost per principal size (top 0-4,
    front or back from 1, left or right from 2); the space rules carry none."""
    seeds = [1, 2, 3, 4, 5, 6]
    timed, space = CemConfig(objective="reorient-time"), CemConfig(objective="reorient-space")
    dims, costs = streams(timed, seeds)
    dims_s, costs_s = streams(space, seeds)
    assert (dims == dims_s).all() and not costs_s.any()
    assert costs[..., 0].max() <= 4 and costs[..., 1].min() >= 1 and costs[..., 2].min() >= 2
    assert set(np.unique(costs[..., 0])) == {0.0, 2.0, 4.0}
    ut = utilizations(timed, (dims, costs), START)
    assert (ut != utilizations(space, (dims_s, costs_s), START)).any()

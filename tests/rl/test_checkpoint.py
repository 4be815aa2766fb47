import pytest
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.checkpoint import load_checkpoint, load_network, save_checkpoint
from step_sim.rl.configs import get_config
from step_sim.rl.networks import StepNet
from step_sim.rl.train_config import config_to_dict


def _payload():
    cfg = get_config("tiny")
    torch.manual_seed(0)
    return cfg, {"config": config_to_dict(cfg), "model": StepNet(cfg.model).state_dict()}


def test_round_trip(tmp_path):
    cfg, payload = _payload()
    path = save_checkpoint(tmp_path / "a.pt", payload)
    assert not (tmp_path / "a.pt.tmp").exists()
    net, data = load_network(path)
    for k, v in payload["model"].items():
        assert torch.equal(net.state_dict()[k], v)
    assert data["config"] == payload["config"]


def test_corrupt_file(tmp_path):
    _, payload = _payload()
    path = save_checkpoint(tmp_path / "a.pt", payload)
    path.write_bytes(path.read_bytes()[:100])
    with pytest.raises(CheckpointError, match="corrupt"):
        load_checkpoint(path)


def test_missing_and_wrong_format(tmp_path):
    with pytest.raises(CheckpointError, match="does not exist"):
        load_checkpoint(tmp_path / "nope.pt")
    torch.save({"hello": 1}, tmp_path / "b.pt")
    with pytest.raises(CheckpointError, match="format"):
        load_checkpoint(tmp_path / "b.pt")


def test_mismatched_model(tmp_path):
    cfg, payload = _payload()
    payload["config"]["model"]["d_model"] = 32
    save_checkpoint(tmp_path / "c.pt", payload)
    with pytest.raises(CheckpointError, match="does not match"):
        load_network(tmp_path / "c.pt")


class _Crafted:
    """A pickle that runs code on load: it would create ``marker``."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        import pathlib

        return (pathlib.Path.touch, (pathlib.Path(self.marker),))


def _crafted_checkpoint(tmp_path):
    marker = tmp_path / "code-ran"
    _, payload = _payload()
    path = tmp_path / "evil.pt"
    torch.save({"format": "step-sim.checkpoint/1", **payload, "x": _Crafted(marker)}, path)
    return path, marker


def test_a_crafted_pickle_is_refused_and_runs_nothing(tmp_path):
    path, marker = _crafted_checkpoint(tmp_path)
    with pytest.raises(CheckpointError, match="other than tensors and plain data") as err:
        load_checkpoint(path)
    assert "\n" not in str(err.value)
    assert not marker.exists()


def test_the_cli_refuses_a_crafted_checkpoint_before_running_it(tmp_path, capsys):
    from step_sim.cli import main

    path, marker = _crafted_checkpoint(tmp_path)
    args = ["episode", "--policy", "step", "--checkpoint", str(path), "--out", str(tmp_path)]
    assert main(args) == 2
    assert "not loaded" in capsys.readouterr().err
    assert not marker.exists()


@pytest.mark.parametrize("config", ["step-cpu", ["a"], {"model": "d_model=64"}])
def test_a_config_of_the_wrong_type_is_a_checkpoint_error(tmp_path, config):
    _, payload = _payload()
    path = save_checkpoint(tmp_path / "a.pt", {**payload, "config": config})
    with pytest.raises(CheckpointError, match="'config' must be a dict"):
        load_network(path)


def test_a_config_out_of_range_is_a_checkpoint_error(tmp_path):
    cfg, payload = _payload()
    payload["config"]["lr"] = -1.0
    path = save_checkpoint(tmp_path / "a.pt", payload)
    with pytest.raises(CheckpointError, match="config field lr -1.0 must be > 0"):
        load_network(path)


def test_shipped_checkpoints_load_without_pickled_objects():
    from pathlib import Path

    shipped = sorted(Path("assets/checkpoints").rglob("*.pt"))
    assert len(shipped) >= 10
    for path in shipped:
        data = load_checkpoint(path)  # weights_only=True inside
        assert isinstance(data["config"], dict)


def test_a_run_with_finished_episodes_checkpoints_plain_data(tmp_path):
    """Finished episodes (``ends``) once carried numpy ints, which weights_only refuses."""
    from step_sim.rl.overrides import apply_overrides
    from step_sim.rl.train import Trainer

    cfg = apply_overrides(get_config("tiny"), ["ppo_updates=12", "workers=2", "rollout_steps=6"])
    t = Trainer(cfg, tmp_path)
    t.run(progress=False)
    t.close()
    data = load_checkpoint(tmp_path / "last.pt")
    assert data["ends"], "no episode finished: the test would not cover ends"
    assert all(type(e["env_index"]) is int for e in data["ends"])


class _Shell:
    """A pickle that calls ``os.system`` (a module torch's loader blocks outright)."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        import os

        return (os.system, (f"touch {self.marker}",))


def test_a_refusal_never_repeats_torchs_advice_to_turn_the_safe_loader_off(tmp_path):
    """Issue 31 row 16: the message quoted 'Re-running torch.load with weights_only set to
    False will likely succeed'."""
    marker = tmp_path / "code-ran"
    _, payload = _payload()
    path = tmp_path / "shell.pt"
    torch.save({"format": "step-sim.checkpoint/1", **payload, "x": _Shell(marker)}, path)
    for bad in (path, _crafted_checkpoint(tmp_path)[0]):
        with pytest.raises(CheckpointError, match="other than tensors and plain data") as err:
            load_checkpoint(bad)
        text = str(err.value)
        assert "weights_only" not in text and "False" not in text and "\n" not in text
    assert not marker.exists()

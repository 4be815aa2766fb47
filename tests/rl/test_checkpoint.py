import pytest
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.checkpoint import load_checkpoint, load_network, save_checkpoint
from step_sim.rl.configs import config_to_dict, get_config
from step_sim.rl.networks import StepNet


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

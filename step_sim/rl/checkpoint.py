"""Atomic, self-describing checkpoints (model, optimizer, RNG states, counters, config).

Written to ``<path>.tmp`` then renamed, so a run killed mid-write leaves the previous
checkpoint intact. Loading checks the format tag and the model config, and turns any
unreadable file into a :class:`CheckpointError` that names the path.
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

import torch

from step_sim.errors import CheckpointError
from step_sim.rl.configs import ModelConfig, config_from_dict
from step_sim.rl.networks import StepNet

FORMAT = "step-sim.checkpoint/1"


def save_checkpoint(path: str | Path, payload: dict[str, Any]) -> Path:
    """Atomically write ``payload`` (must hold 'model' state and 'config' dict)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    buf = io.BytesIO()
    torch.save({"format": FORMAT, **payload}, buf)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        f.write(buf.getvalue())
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    return path


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if path.is_dir():
        path = path / "last.pt"
    if not path.exists():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist")
    try:
        data = torch.load(path, map_location="cpu", weights_only=False)
    except Exception as exc:
        raise CheckpointError(
            f"checkpoint {str(path)!r} is corrupt or not a torch file: {exc}"
        ) from exc
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise CheckpointError(f"checkpoint {str(path)!r} has format {got!r}; expected {FORMAT!r}")
    for key in ("model", "config"):
        if key not in data:
            raise CheckpointError(f"checkpoint {str(path)!r} lacks {key!r}")
    return data


def load_network(path: str | Path) -> tuple[StepNet, dict[str, Any]]:
    """The network of a checkpoint (eval mode) and the checkpoint dict."""
    data = load_checkpoint(path)
    try:
        cfg = config_from_dict(data["config"])
        net = StepNet(cfg.model)
        net.load_state_dict(data["model"])
    except (TypeError, KeyError, RuntimeError) as exc:
        raise CheckpointError(
            f"checkpoint {str(path)!r} does not match the network: {exc}"
        ) from exc
    net.eval()
    return net, data


def check_model_config(data: dict, model: ModelConfig, path: str | Path) -> None:
    saved = data["config"].get("model")
    try:  # fields added later take their defaults in older checkpoints
        saved = vars(ModelConfig(**saved))
    except TypeError:
        pass
    if saved != vars(model):
        raise CheckpointError(
            f"checkpoint {str(path)!r} was written for model {saved}, this run uses {vars(model)}"
        )

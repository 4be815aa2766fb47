"""Atomic, self-describing checkpoints (model, optimizer, RNG states, counters, config).

Written through :mod:`step_sim.files` (temp file, fsync, rename), so a run killed
mid-write leaves the previous checkpoint intact. A checkpoint holds only tensors, numbers,
strings, lists, tuples and dicts, and loads with ``torch.load(weights_only=True)``: a file
carrying any other pickled object (a crafted ``__reduce__``, a class to import) is refused
with one line and nothing in it runs. Loading checks the format tag, the config's types
and the model config, and turns any unreadable file into a :class:`CheckpointError` that
names the path.
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import torch

from step_sim.errors import CheckpointError, ConfigError
from step_sim.files import write_bytes
from step_sim.rl.networks import StepNet
from step_sim.rl.train_config import ModelConfig, TrainConfig, config_from_dict

FORMAT = "step-sim.checkpoint/1"


def save_checkpoint(path: str | Path, payload: dict[str, Any]) -> Path:
    """Atomically write ``payload`` (must hold 'model' state and 'config' dict)."""
    buf = io.BytesIO()
    torch.save({"format": FORMAT, **payload}, buf)
    return write_bytes(path, buf.getvalue())


def load_checkpoint(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if path.is_dir():
        path = path / "last.pt"
    if not path.exists():
        raise CheckpointError(f"checkpoint {str(path)!r} does not exist")
    try:
        data = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # UnpicklingError and the rest: one line naming the file
        why = _first_line(exc)
        if "global" in why.lower():  # a class or function to import: refused, nothing ran
            raise CheckpointError(
                f"checkpoint {str(path)!r} holds objects other than tensors and plain data "
                f"and was not loaded ({why})"
            ) from None
        raise CheckpointError(
            f"checkpoint {str(path)!r} is corrupt or not a torch file: {why}"
        ) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        got = data.get("format") if isinstance(data, dict) else type(data).__name__
        raise CheckpointError(f"checkpoint {str(path)!r} has format {got!r}; expected {FORMAT!r}")
    for key in ("model", "config"):
        if key not in data:
            raise CheckpointError(f"checkpoint {str(path)!r} lacks {key!r}")
    config = data["config"]
    if not isinstance(config, dict) or not isinstance(config.get("model", {}), dict):
        raise CheckpointError(
            f"checkpoint {str(path)!r}: 'config' must be a dict with a dict 'model', "
            f"got {type(config).__name__}"
        )
    if not isinstance(data["model"], dict):
        raise CheckpointError(f"checkpoint {str(path)!r}: 'model' must be a state dict")
    return data


TORCH_ADVICE = ("weights_only", "Weights only load failed", "Check the documentation",
                "Do it only if", "allowlist", "add_safe_globals", "safe_globals")  # fmt: skip
"""Phrases of torch's load errors that advise turning the safe loader off (or widening
it): never repeated in a refusal, which must not suggest running the file's code."""


def _first_line(exc: Exception) -> str:
    """The informative line of torch's multi-paragraph load errors (never its advice)."""
    lines = [ln.strip() for ln in str(exc).splitlines() if ln.strip()]
    for i, ln in enumerate(lines):
        if "Unsupported global" in ln:
            return ln.split(" was not an allowed global")[0]
        if "unsupported GLOBAL" in ln:  # a global of a module torch blocks (os, posix, ...)
            return ln.split(" whose module")[0].removeprefix("Trying to load ")
        if ln.endswith("WeightsUnpickler error:") and i + 1 < len(lines):
            return lines[i + 1]
    plain = [ln for ln in lines if not any(a in ln for a in TORCH_ADVICE)]
    if plain:
        return plain[0].split(". ")[0].rstrip(".")
    return "refused by the weights-only loader" if lines else type(exc).__name__


def load_network(path: str | Path) -> tuple[StepNet, dict[str, Any]]:
    """The network of a checkpoint (eval mode) and the checkpoint dict."""
    data = load_checkpoint(path)
    try:
        cfg = config_from_dict(data["config"])
        net = StepNet(cfg.model)
        net.load_state_dict(data["model"])
    except (TypeError, KeyError, RuntimeError, ValueError, AttributeError) as exc:
        raise CheckpointError(
            f"checkpoint {str(path)!r} does not match the network: {_first_line(exc)}"
        ) from None
    net.eval()
    return net, data


def check_model_config(data: dict, model: ModelConfig, path: str | Path) -> None:
    saved = data["config"].get("model")
    try:  # fields added later take their defaults in older checkpoints
        saved = vars(ModelConfig(**saved))
    except (TypeError, ValueError):
        pass
    if saved != vars(model):
        raise CheckpointError(
            f"checkpoint {str(path)!r} was written for model {saved}, this run uses {vars(model)}"
        )


def resume_config(resume: str | Path) -> TrainConfig:
    """The config stored in a run directory's checkpoint."""
    try:
        return config_from_dict(load_checkpoint(Path(resume))["config"])
    except ConfigError as exc:
        raise CheckpointError(f"checkpoint {str(resume)!r} has a bad config: {exc}") from None

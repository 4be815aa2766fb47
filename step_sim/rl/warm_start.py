"""Starting a training run from another run's weights (``TrainConfig.init_checkpoint``).

The stored network may differ from the run's in two ways the run can absorb exactly:

* it reads fewer of the placement features (``face_features``) than the run: the item
  embedding gets zero input columns for the others (:func:`~step_sim.rl.networks.widen_face_features`),
  so the wider network computes exactly what the stored one did until training moves them;
* its time input's normaliser (``time_scale``) is another cost model's (assigned 7 units,
  a table its scale in seconds): the run's normaliser is taken, so the same weights see the
  same normalised costs.

Any other difference of architecture is a one-line CheckpointError.
"""

from __future__ import annotations

from pathlib import Path

from step_sim.rl.checkpoint import check_model_config, load_network
from step_sim.rl.networks import widen_face_features
from step_sim.rl.train_config import ModelConfig


def _with_model(init: dict, **fields) -> dict:
    """``init`` (a checkpoint) with ``fields`` replaced in its stored model config."""
    model = {**init["config"]["model"], **fields}
    return {**init, "config": {**init["config"], "model": model}}


def warm_start_weights(path: Path, ours: ModelConfig) -> dict:
    """The state dict of the network stored at ``path``, made loadable by a network of
    ``ours`` (see the module docstring)."""
    net, init = load_network(path)
    state = net.state_dict()
    if net.cfg.face_features < ours.face_features:
        init = _with_model(init, face_features=ours.face_features)
        state = widen_face_features(state, ours.face_features)
    if net.cfg.time_scale != ours.time_scale:
        init = _with_model(init, time_scale=ours.time_scale)
    check_model_config(init, ours, path)
    return state

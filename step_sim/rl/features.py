"""Observation dicts (the packing env's contract) -> batched torch tensors."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import torch

OBS_KEYS = ("ems", "ems_mask", "item_faces", "time_costs", "action_mask", "item_mask")
OPTIONAL_KEYS = ("face_features",)
"""Stacked when every observation has them (EnvConfig.face_features)."""


def _keys(observations) -> tuple[str, ...]:
    extra = tuple(k for k in OPTIONAL_KEYS if all(k in o for o in observations))
    return OBS_KEYS + extra


def stack_obs(observations: Sequence[dict]) -> dict[str, np.ndarray]:
    """Stack a list of env observations into arrays with a leading batch axis."""
    return {k: np.stack([o[k] for o in observations]) for k in _keys(observations)}


def obs_to_tensors(obs: dict[str, np.ndarray], preference: np.ndarray) -> dict[str, torch.Tensor]:
    """Batched obs (leading batch axis, as from :func:`stack_obs`) + (B, 2) preferences."""
    keys = OBS_KEYS + tuple(k for k in OPTIONAL_KEYS if k in obs)
    out = {k: torch.as_tensor(np.asarray(obs[k], dtype=np.float32)) for k in keys}
    out["preference"] = torch.as_tensor(np.asarray(preference, dtype=np.float32))
    return out


def single_obs_to_tensors(obs: dict, preference: np.ndarray) -> dict[str, torch.Tensor]:
    """One observation (no batch axis) -> batch of one."""
    return obs_to_tensors(stack_obs([obs]), np.asarray(preference, np.float32)[None])


def with_face_features(env, obs: dict) -> dict:
    """``obs`` plus ``face_features`` computed from ``env``'s height map, for a network that
    reads them when the env was built without ``face_features`` (e.g. the physics bridge)."""
    if "face_features" in obs:
        return obs
    return {**obs, "face_features": env.unwrapped.face_features_of(obs)}

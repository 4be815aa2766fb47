"""The env's observation (``PackingEnv``'s module docstring lists its keys): its space
and how one is built from the env's proposals, costs and masks.

Everything is float32 except the int8 masks; EMS rows are zero padded to ``n_ems``. The
optional ``face_features`` key (``EnvConfig.face_features``) is the env's to add: it
reads the bin and the placement module's keys (``PackingEnv.face_features_of``).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from step_sim.packing.candidate_features import OBS_FEATURES
from step_sim.packing.env_config import EnvConfig


def observation_space(cfg: EnvConfig, n_actions: int) -> spaces.Dict:
    """The env's observation space (the module docstring lists it)."""
    big = float(max(cfg.bin_size))
    n = n_actions
    extra = {}
    if cfg.face_features:
        extra["face_features"] = spaces.Box(0.0, np.inf, (n, len(OBS_FEATURES)), np.float32)
    return spaces.Dict(
        {
            **extra,
            "ems": spaces.Box(0.0, big, (cfg.n_ems, 6), np.float32),
            "ems_mask": spaces.Box(0, 1, (cfg.n_ems,), np.int8),
            "item_faces": spaces.Box(-1.0, big, (n, 7), np.float32),
            "time_costs": spaces.Box(0.0, np.finfo(np.float32).max, (n, 1), np.float32),
            "action_mask": spaces.Box(0, 1, (n,), np.int8),
            "item_mask": spaces.Box(0, 1, (n,), np.int8),
        }
    )


def observation(cfg: EnvConfig, ems_rows, rows, costs, mask, item_mask) -> dict:
    """One observation without ``face_features``: ``ems_rows`` (the bin's EMS, at most
    ``cfg.n_ems``), ``rows`` (per action the placed size, proposed position and rotated
    flag), ``costs`` (per action, cost-model units) and the action and item masks."""
    ems = np.zeros((cfg.n_ems, 6), np.float32)
    ems[: len(ems_rows)] = ems_rows
    ems_mask = np.zeros(cfg.n_ems, np.int8)
    ems_mask[: len(ems_rows)] = 1
    return {
        "ems": ems,
        "ems_mask": ems_mask,
        "item_faces": rows.copy(),
        "time_costs": costs.astype(np.float32)[:, None],
        "action_mask": mask.astype(np.int8),
        "item_mask": item_mask.copy(),
    }

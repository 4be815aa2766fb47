"""The ``step-sim.episode/1`` record of a :class:`~step_sim.packing.env.PackingEnv`
episode and its placement entries (:class:`Placement`): what was drawn, placed and
removed, and the config that decides how it was played (``step_sim.packing.records``
validates it).

Keys that older records lack are written only when they differ from what those records
played (a face or slot filter, an end rule other than ``none-fits``, the bin's name,
kept-out cells, obstacles, removals), so the records of earlier runs keep their bytes.
"""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.bins import bin_name, keep_out_json
from step_sim.packing.end_rules import EndRule
from step_sim.packing.preference import check_preference
from step_sim.packing.records import RECORD_SCHEMA


@dataclass(frozen=True)
class Placement:
    """One executed pick-and-place."""

    item: int
    face: str
    rotated: bool
    position: tuple[int, int, int]
    size: tuple[int, int, int]
    time_cost: float

    def to_json(self) -> dict:
        return {
            "item": self.item,
            "face": self.face,
            "rotated": self.rotated,
            "position": list(self.position),
            "size": list(self.size),
            "time_cost": self.time_cost,
        }


def episode_record(env, policy: str, preference) -> dict:
    """The record of ``env``'s episode so far, played by ``policy`` at ``preference``."""
    cfg, placements = env.config, env.placements
    rec = {
        "schema": RECORD_SCHEMA,
        "bin_size": list(cfg.bin_size),
        "buffer_size": env.k,
        "seed": env.seed_value,
        "policy": str(policy),
        "preference": [float(p) for p in check_preference(preference)],
        "cost_model": env.cost_model.describe(),
        "items": [it.to_json() for it in env.items],
        "placements": [p.to_json() for p in placements],
        "utilization": env.bin.utilization,
        "total_time": env.total_time,
        "env": {
            "n_ems": cfg.n_ems,
            "placement": env.placement.name,
            "faces": list(cfg.faces),
            "item_low": cfg.item_low,
            "item_high": env.sampler.high,
            "variable_share": cfg.variable_share,
        },
    }
    if cfg.face_filter is not None:
        rec["env"]["face_filter"] = str(cfg.face_filter.name)
    if cfg.slot_filter is not None:
        rec["env"]["slot_filter"] = str(cfg.slot_filter.name)
    if cfg.block_top_min_y:  # absent: 0, as every older record
        rec["env"]["block_top_min_y"] = int(cfg.block_top_min_y)
    if cfg.end_rule is not EndRule.NONE_FITS:  # absent: none-fits, as every older record
        rec["env"]["end_rule"] = cfg.end_rule.value
    name = bin_name(cfg.bin_size, cfg.keep_out)
    if name is not None:  # absent: a custom grid
        rec["bin"] = name
    if cfg.keep_out:  # absent: no kept-out cells, as every record of the paper's bin
        rec["keep_out"] = keep_out_json(cfg.keep_out)
    obstacles, removed = env.obstacles, env.withdrawn
    if obstacles:
        rec["obstacles"] = obstacles
    if removed:
        rec["removed"] = removed
        rec["total_time"] = env.total_time + sum(w["time_cost"] for w in removed)
    return rec

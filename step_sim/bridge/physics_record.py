"""The record of one closed-loop physics episode: the grid env's record priced by the
measured seconds, with the ``sim`` block of what the cell did (docs/design.md, "Episode
records"; ``packing.records_sim`` validates it).

:func:`physics_record` assembles it from a finished
:class:`~step_sim.bridge.closed_loop.ClosedLoop`: refusals' arm time not yet charged goes
to the last action, every placement and removal takes its measured seconds, and the
``sim`` block lists the actions, refusals, the reject lane and every box's fate counts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from step_sim.bridge.cell_checks import count_outcomes, disturbed
from step_sim.packing.end_rules import CLOSED_REASON

WALL_CLOCK_KEYS = ("wall_s", "render")
"""Keys of ``record["sim"]`` that depend on the machine, not on the seed."""


def without_wall_clock(rec: dict) -> dict:
    """``rec`` without the :data:`WALL_CLOCK_KEYS` of its ``sim`` block: what two runs of
    one spec must agree in."""
    return rec | {"sim": {k: v for k, v in rec["sim"].items() if k not in WALL_CLOCK_KEYS}}


@dataclass
class PhysicsEpisode:
    """What one closed-loop episode produced."""

    record: dict
    """The episode record (validates with ``step-sim validate``)."""
    video: dict | None = None
    """Video stats (path, frames, size, render_s) when one was rendered."""
    timings: dict = field(default_factory=dict)
    """Wall seconds: ``build`` (env, policy, cell) and ``loop`` (decisions + physics)."""
    cell_env: object = None
    """The cell's composer environment at the end (``.physics`` to render it; it owns
    the physics, which lives as long as this does; not picklable)."""


def physics_record(loop) -> PhysicsEpisode:
    """The record of the finished closed loop ``loop`` (a ``ClosedLoop``), its video stats
    and timings."""
    _charge_pending(loop)
    rec = loop.env.record(loop.episode.policy_name, loop.episode.preference)
    rec["cost_model"] = {"name": "measured", "units": "s", "planning": rec["cost_model"]}
    for p in rec["placements"]:
        p["time_cost"] = round(loop.measured[int(p["item"])], 4)
    removed = rec.get("removed", [])
    for r in removed:
        if int(r["item"]) in loop.measured:
            r["time_cost"] = round(loop.measured[int(r["item"])], 4)
    rec["total_time"] = float(
        sum(p["time_cost"] for p in rec["placements"]) + sum(r["time_cost"] for r in removed)
    )
    rec["seed_root"] = loop.spec.seed
    knocked_off = disturbed(
        loop.env.placements, loop.task, loop.cell, loop.by_id, loop.index, loop.executor.cfg
    )
    t_end = time.perf_counter()
    rec["sim"] = sim_block(loop, removed, knocked_off, t_end)
    stats = loop.video.stats() if loop.video is not None else None
    if stats is not None:
        rec["sim"]["render"] = stats
    timings = {"build": loop.t_loop - loop.t0, "loop": t_end - loop.t_loop}
    return PhysicsEpisode(rec, stats, timings, loop.cell_env)


def _charge_pending(loop) -> None:
    """Refusals after the last action (then a diversion, or the end): their arm time goes
    to the last action, as a refusal's goes to the next one."""
    if loop.pending_s and loop.entries:
        last = loop.entries[-1]
        last["total_s"] = round(last["total_s"] + loop.pending_s, 4)
        loop.measured[int(last["item"])] += loop.pending_s
        loop.pending_s = 0.0


def closed_block(loop) -> dict:
    """``{"closed": {"item", "reason"}}`` where the end rule closed the bin on the head
    box (``head-fits-nowhere``: it fits nowhere, it stays on the belt), else empty."""
    head = loop.env.closed_on_head() if loop.stopped is None else None
    if head is None:
        return {}
    return {"closed": {"item": head, "reason": CLOSED_REASON}}


def sim_block(loop, removed: list[dict], knocked_off, t_end: float) -> dict:
    """The record's ``sim`` extras of ``loop`` (``removed``: the record's removals,
    ``knocked_off``: ``cell_checks.disturbed``, ``t_end``: the loop's end on the
    performance clock)."""
    spec, env = loop.spec, loop.env
    lane = set(loop.diverted) | set(env.filtered)  # the reject lane, not lost boxes
    seal = {} if spec.seal_scale == 1.0 else {"seal_scale": spec.seal_scale}
    return {
        "task": spec.task,
        **seal,  # the shipped seal: the block as before
        "cell_m": float(loop.task.bin.cell_m),
        "closed_loop": True,
        "episode": spec.index,
        "physics_seed": loop.episode.physics_seed,
        "actions": loop.entries,
        "rejected": loop.rejected,
        "diverted": loop.diverted,
        "filtered": env.filtered,
        "rejected_s": round(sum(r["sim_s"] for r in loop.rejected), 4),
        "unassigned_s": round(loop.pending_s, 4),
        "belt_rest_s": round(loop.rest_s, 4),
        "outcomes": count_outcomes(loop.entries),
        "obstacles": sum(1 for r in removed if r["block"] is not None),
        "outside_bin": sum(1 for r in removed if r["block"] is None and r["item"] not in lane),
        "disturbed": knocked_off,
        "moved_outside": sorted(i for i, b in loop.moved.items() if b is None),
        "faces": loop.faces,
        "stopped": loop.stopped,
        **closed_block(loop),
        "sim_s": round(float(loop.physics.data.time), 2),
        "wall_s": round(t_end - loop.t0, 2),
    }

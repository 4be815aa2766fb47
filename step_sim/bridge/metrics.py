"""What physics episodes report, computed from their records alone (typed outcomes).

* :func:`episode_metrics`: one episode's summary (``episode --sim`` prints and writes it).
* :func:`physics_row`: many episodes as one row with 95 % intervals (``evaluate --sim``):
  rates pooled over all actions with Wilson intervals (episodes' actions are not
  independent, so the intervals are a lower bound on the spread between runs); means by
  the percentile bootstrap, over actions (measured s, retries) or over episodes
  (utilization on target, seconds per item on target).
* :func:`decision_row` (a part of the physics row): what an operator counts, every
  decision the planner made (executed or refused) and every box that entered the cell by
  its fate (:func:`box_fates`), printed by :func:`decision_text`.
* :func:`action_rows`: one flat row per action for the per-action CSV.

Outcomes are counted by the enum (``step_sim.control.outcome.Outcome``); a record written
before the enum existed is read through ``MeasuredAction.from_record``.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from step_sim.stats import bootstrap_mean, wilson

ACTION_COLUMNS = (
    "episode",
    "item",
    "face",
    "surface",
    "mass_kg",
    "level",
    "planned_s",
    "measured_s",
    "retries",
    "outcome",
    "reason",
)
"""Columns of the per-action CSV (``planned_s`` in the planning cost model's units)."""


def outcomes(rec: dict) -> list:
    """The typed outcome of each action of a physics record, in order."""
    from step_sim.control.measure import MeasuredAction

    return [MeasuredAction.from_record(a).outcome for a in rec["sim"]["actions"]]


def util_on_target(rec: dict) -> float:
    """Utilization (0..1) of the boxes that end on their cells: the record's (the grid's
    placed volume) less the volume of placed boxes a later action knocked off their cells
    (``sim.disturbed``; the grid keeps them placed, physics does not)."""
    knocked = set(rec["sim"].get("disturbed", []))
    if not knocked:
        return float(rec["utilization"])
    dims = {int(it["id"]): it["dims"] for it in rec["items"]}
    lost = sum(
        int(np.prod(dims[int(p["item"])])) for p in rec["placements"] if p["item"] in knocked
    )
    return float(rec["utilization"]) - lost / float(np.prod(rec["bin_size"]))


def lost_boxes(rec: dict) -> int:
    """Boxes that end outside the bin: actions with ``Outcome.OUTSIDE`` plus placed boxes a
    later action pushed out (``sim.moved_outside``)."""
    from step_sim.control.outcome import Outcome

    return sum(1 for o in outcomes(rec) if o is Outcome.OUTSIDE) + len(
        rec["sim"].get("moved_outside", [])
    )


def bin_share(rec: dict) -> float:
    """Share of the physical bin's inner volume that the record's grid spans (the grid of
    ``rec["bin_size"]`` cells of ``sim.cell_m``, against the cell layout's
    ``bin_inner``): utilization of the grid times this is utilization of the real bin."""
    from step_sim.sim.layout import DEFAULT_LAYOUT

    cell = float(rec["sim"].get("cell_m", DEFAULT_LAYOUT.cell_m))
    grid = float(np.prod(rec.get("bin_size", DEFAULT_LAYOUT.grid))) * cell**3
    return grid / float(np.prod(DEFAULT_LAYOUT.bin_inner))


def decisions(rec: dict) -> dict:
    """What an operator counts in one episode: every item-face the planner chose, executed
    (an action) or refused before the box moved (``sim.rejected``), the refusals by cause,
    and the boxes that left by the reject lane (diverted after every face was refused;
    filtered on arrival, when the cell's grip check left no face) or were knocked off
    their cells by a later action."""
    from step_sim.control.outcome import Outcome, parse_outcome

    sim = rec["sim"]
    outs = outcomes(rec)
    refused = Counter(parse_outcome(r["outcome"]).value for r in sim.get("rejected", []))
    return {
        "decisions": len(outs) + sum(refused.values()),
        "placed": sum(1 for o in outs if o is Outcome.PLACED),
        "refused": dict(sorted(refused.items())),
        "diverted": len(sim.get("diverted", [])),
        "filtered": len(sim.get("filtered", [])),
        "knocked_off": len(sim.get("disturbed", [])),
    }


BOX_FATES = (
    "on_target",
    "knocked_off",
    "off_target",
    "dropped_in_bin",
    "outside",
    "diverted",
    "filtered",
    "on_belt",
)
"""Where every box that entered the cell ends, one fate each (:func:`box_fates`)."""


def box_fates(rec: dict) -> dict:
    """Every box that entered the cell (the record's ``items``: the stream as far as the
    belt brought it) accounted for once: on its cell; placed, then knocked off its cell by a
    later action (still in the bin); released off target or tipped; dropped in the bin on
    the way (a failed carry); outside the bin (lost, or pushed out after its placement);
    diverted or filtered down the reject lane; still on the belt when the episode ended.
    ``entered`` is their sum, and ``tipped`` (the released boxes that settled tilted, a
    part of ``off_target``) is reported beside them. Raises ``RecordError`` where the
    record's lists disagree (a box in two fates, a fate naming no entered box, more boxes
    left on the belt than it holds): a lost box is an error, not a count."""
    from step_sim.control.outcome import Outcome
    from step_sim.errors import RecordError

    sim = rec["sim"]
    fate: dict[int, str] = {}

    def put(item, where: str) -> None:
        item = int(item)
        if item in fate:
            raise RecordError(
                f"box accounting: item {item} is both {fate[item]} and {where}; "
                f"each box has one of {', '.join(BOX_FATES)}"
            )
        fate[item] = where

    knocked, pushed_out = set(sim.get("disturbed", [])), set(sim.get("moved_outside", []))
    tipped = 0
    for a, o in zip(sim["actions"], outcomes(rec), strict=True):
        if o is Outcome.PLACED:
            item = int(a["item"])
            put(item, "outside" if item in pushed_out else
                "knocked_off" if item in knocked else "on_target")  # fmt: skip
        elif o is Outcome.OUTSIDE:
            put(a["item"], "outside")
        elif o.released:
            tipped += o is Outcome.TIPPED
            put(a["item"], "off_target")
        else:  # a failed carry: the join withdrew it where it lay in the bin
            put(a["item"], "dropped_in_bin")
    for lane in ("diverted", "filtered"):
        for item in sim.get(lane, []):
            put(item, lane)
    entered = {int(it["id"]) for it in rec["items"]}
    stray = sorted(set(fate) - entered)
    if stray:
        raise RecordError(f"box accounting: items {stray} have a fate but never entered the cell")
    on_belt = len(entered) - len(fate)
    held = int(rec.get("buffer_size", on_belt))
    if on_belt > held:
        raise RecordError(
            f"box accounting: {on_belt} boxes unaccounted for, more than the belt's "
            f"{held} slots hold at the end"
        )
    counts = {k: sum(1 for v in fate.values() if v == k) for k in BOX_FATES[:-1]}
    return {"entered": len(entered), **counts, "on_belt": on_belt, "tipped": tipped}


METRICS_SCHEMA = "step-sim.episode-metrics/1"
"""Schema of the metrics file written beside a physics episode's record."""


def episode_metrics(rec: dict) -> dict:
    """Summary of one physics episode record."""
    from step_sim.control.outcome import Outcome

    acts = rec["sim"]["actions"]
    outs = outcomes(rec)
    tot = np.array([a["total_s"] for a in acts], float)
    released = [a for a, o in zip(acts, outs, strict=True) if o.released]
    on_target = sum(1 for o in outs if o is Outcome.PLACED)
    return {
        "policy": rec["policy"],
        "task": rec["sim"]["task"],
        "seed": rec.get("seed_root"),
        "actions": len(acts),
        "on_target": on_target,
        "outcomes": {o.value: sum(1 for x in outs if x is o) for o in Outcome},
        "utilization_pct": round(100 * float(rec["utilization"]), 2),
        "util_on_target_pct": round(100 * util_on_target(rec), 2),
        "lost_boxes": lost_boxes(rec),
        "measured_s": round(float(tot.sum()), 2),
        "s_per_action": round(float(tot.mean()), 2) if len(tot) else 0.0,
        "s_per_item_on_target": round(float(tot.sum()) / on_target, 2) if on_target else None,
        "retries": int(sum(a["retries"] for a in acts)),
        "obstacles": rec["sim"].get("obstacles", 0),
        "outside_bin": rec["sim"].get("outside_bin", 0),
        "disturbed": len(rec["sim"].get("disturbed", [])),
        "max_settle_mm": round(max((a["settle_mm"] for a in released), default=0.0), 1),
        "max_tilt_deg": round(max((a["tilt_deg"] for a in released), default=0.0), 1),
        "faces": rec["sim"].get("faces", {}),
        "decisions": decisions(rec),
        "boxes": box_fates(rec),
        "util_of_bin_pct": round(100 * util_on_target(rec) * bin_share(rec), 2),
        "stopped": rec["sim"].get("stopped"),
        "wall_s": rec["sim"]["wall_s"],
        "sim_s": rec["sim"]["sim_s"],
        "render": rec["sim"].get("render"),
    }


def physics_row(records: list[dict], seed: int = 0) -> dict:
    """The physics row of many episodes: each figure a ``stats.Interval`` as JSON."""
    from step_sim.control.outcome import Outcome

    outs = [o for rec in records for o in outcomes(rec)]
    acts = [a for rec in records for a in rec["sim"]["actions"]]
    n = len(outs)
    per_item = []
    for rec in records:
        placed = sum(1 for o in outcomes(rec) if o is Outcome.PLACED)
        if placed:
            per_item.append(sum(a["total_s"] for a in rec["sim"]["actions"]) / placed)
    secs = [a["total_s"] for a in acts]

    def rate(*kinds):
        return wilson(sum(1 for o in outs if o in kinds), n).scaled(100).to_json(2)

    return {
        "episodes": len(records),
        "actions": n,
        "on_target_pct": rate(Outcome.PLACED),
        "lost_pct": wilson(sum(lost_boxes(r) for r in records), n).scaled(100).to_json(2),
        "tipped_pct": rate(Outcome.TIPPED),
        "util_on_target_pct": bootstrap_mean(
            [100 * util_on_target(r) for r in records], seed
        ).to_json(2),
        "measured_s": bootstrap_mean(secs, seed).to_json(3),
        "measured_s_std": round(float(np.std(secs, ddof=1)), 3) if n > 1 else 0.0,
        "s_per_item": bootstrap_mean(per_item, seed).to_json(3),
        "retries_per_action": bootstrap_mean([a["retries"] for a in acts], seed).to_json(3),
        "outcomes": {o.value: sum(1 for x in outs if x is o) for o in Outcome},
        "stopped_episodes": sum(1 for r in records if r["sim"].get("stopped")),
        "rejected_plans": sum(len(r["sim"].get("rejected", [])) for r in records),
        "diverted": sum(len(r["sim"].get("diverted", [])) for r in records),
        **decision_row(records, seed),
    }


def decision_row(records: list[dict], seed: int = 0) -> dict:
    """The per-decision part of :func:`physics_row`: the decisions, the share placed per
    decision and refused per decision (Wilson), refusals by cause, boxes diverted,
    filtered and knocked off (the last per placed box, Wilson), every box that entered the
    cell by its fate (:func:`box_fates`, summed; the reject lane and the boxes outside as a
    share of them, Wilson), utilization of the grid and of the real bin, the simulated cycle
    seconds per placed box and placed boxes per hour (bootstrap over episodes)."""
    per = [decisions(r) for r in records]
    fates = [box_fates(r) for r in records]
    n = sum(d["decisions"] for d in per)
    placed = sum(d["placed"] for d in per)
    causes = sum((Counter(d["refused"]) for d in per), Counter())
    refused = sum(causes.values())
    cycle = [float(r["sim"]["sim_s"]) / d["placed"] for r, d in zip(records, per, strict=True)
             if d["placed"]]  # fmt: skip
    per_hour = [3600.0 * d["placed"] / float(r["sim"]["sim_s"])
                for r, d in zip(records, per, strict=True) if float(r["sim"]["sim_s"]) > 0]  # fmt: skip
    boxes = {k: sum(f[k] for f in fates) for k in ("entered", *BOX_FATES, "tipped")}
    return {
        "boxes": boxes,
        "lane_pct": wilson(boxes["diverted"] + boxes["filtered"], boxes["entered"])
        .scaled(100)
        .to_json(2),
        "outside_pct": wilson(boxes["outside"], boxes["entered"]).scaled(100).to_json(2),
        "boxes_per_hour": bootstrap_mean(per_hour, seed).to_json(1),
        "decisions": n,
        "placed_per_decision_pct": wilson(placed, n).scaled(100).to_json(2),
        "refused_per_decision_pct": wilson(refused, n).scaled(100).to_json(2),
        "refused_by_cause": dict(sorted(causes.items())),
        "filtered": sum(d["filtered"] for d in per),
        "knocked_off_pct": wilson(sum(d["knocked_off"] for d in per), placed)
        .scaled(100)
        .to_json(2),
        "util_of_bin_pct": bootstrap_mean(
            [100 * util_on_target(r) * bin_share(r) for r in records], seed
        ).to_json(2),
        "cycle_s_per_placed": bootstrap_mean(cycle, seed).to_json(3),
    }


NAME_WIDTH = 28
"""Width of the row label column (longer labels widen it)."""


def row_header(name_width: int = NAME_WIDTH) -> str:
    """The header line above :func:`row_text` lines."""
    return (
        f"{'row':<{name_width}} {'eps':>4} {'acts':>5}  {'on target %':<22} {'lost %':<20} "
        f"{'tipped %':<20} {'util on target %':<22} {'measured s (std)':<28} "
        f"{'s / item':<22} {'retries':<20}"
    ).rstrip()


def row_text(name: str, row: dict, name_width: int = NAME_WIDTH) -> str:
    """One printed line of :func:`physics_row` (value [95 % interval])."""

    def iv(key, fmt=".1f"):
        d = row[key]
        return "-" if d["n"] == 0 else f"{d['value']:{fmt}} [{d['lo']:{fmt}}, {d['hi']:{fmt}}]"

    secs = f"{iv('measured_s', '.2f')} ({row['measured_s_std']:.2f})"
    return (
        f"{name:<{name_width}} {row['episodes']:>4} {row['actions']:>5}  "
        f"{iv('on_target_pct'):<22} {iv('lost_pct'):<20} {iv('tipped_pct'):<20} "
        f"{iv('util_on_target_pct'):<22} {secs:<28} {iv('s_per_item', '.2f'):<22} "
        f"{iv('retries_per_action', '.2f'):<20}"
    ).rstrip()


def decision_header(name_width: int = NAME_WIDTH) -> str:
    """The header line above :func:`decision_text` lines."""
    return (
        f"{'row':<{name_width}} {'decisions':>9}  {'placed / decision %':<22} "
        f"{'refused %':<20} {'lane % of boxes':<20} {'knocked off % placed':<22} "
        f"{'outside % of boxes':<20} {'util of bin %':<22} {'cycle s / placed':<22} "
        f"{'boxes / h':<22}"
    ).rstrip()


def decision_text(name: str, row: dict, name_width: int = NAME_WIDTH) -> str:
    """One printed line of :func:`decision_row`: what an operator counts, per decision;
    then the refusals by cause and every box that entered the cell by its fate."""

    def iv(key, fmt=".1f"):
        d = row[key]
        return "-" if d["n"] == 0 else f"{d['value']:{fmt}} [{d['lo']:{fmt}}, {d['hi']:{fmt}}]"

    line = (
        f"{name:<{name_width}} {row['decisions']:>9}  {iv('placed_per_decision_pct'):<22} "
        f"{iv('refused_per_decision_pct'):<20} {iv('lane_pct'):<20} "
        f"{iv('knocked_off_pct'):<22} {iv('outside_pct'):<20} {iv('util_of_bin_pct'):<22} "
        f"{iv('cycle_s_per_placed', '.2f'):<22} {iv('boxes_per_hour', '.0f'):<22}"
    ).rstrip()
    causes = ", ".join(f"{k} {v}" for k, v in row["refused_by_cause"].items()) or "none"
    b = row["boxes"]
    fates = " + ".join(f"{b[k]} {k.replace('_', ' ')}" for k in BOX_FATES)
    return (
        f"{line}\n{'':<{name_width}}   refused by cause: {causes}\n"
        f"{'':<{name_width}}   boxes: {b['entered']} entered = {fates} "
        f"({b['tipped']} tipped)"
    )


def action_rows(rec: dict) -> list[dict]:
    """One CSV row per action (:data:`ACTION_COLUMNS`)."""
    out = []
    for a, o in zip(rec["sim"]["actions"], outcomes(rec), strict=True):
        out.append(
            {
                "episode": rec["sim"].get("episode", 0),
                "item": a["item"],
                "face": a.get("face", ""),
                "surface": a.get("surface", ""),
                "mass_kg": a.get("mass_kg", ""),
                "level": a.get("level", ""),
                "planned_s": a.get("planned_s", ""),
                "measured_s": a["total_s"],
                "retries": a["retries"],
                "outcome": o.value,
                "reason": a.get("reason", ""),
            }
        )
    return out

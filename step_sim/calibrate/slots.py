"""The conveyor-slot term of the table: each face's time from each slot of the 3-slot belt.

The main calibration runs every trial on ``pack_buffer1``: one box alone on the belt, in
the middle of the three slots an episode picks from. An episode on ``pack_buffer3``
picks from slot 0, 1 or 2 (-0.46 / 0 / +0.46 m along the belt), with neighbours on the
others, and the reorientation depends on that: the staging detours and the wrist's way
round the neighbours differ by slot (``experiments/results/physics_episodes.md``:
left-face reorientation 4.0 s from slot 0, 8.1 s from slot 2, 1.3 s alone).

The slot trials measure it as a paired difference. For each face, ``boxes`` trials of the
main plan (surface 0, start level 0, seeded sample) each run four times: alone on
``pack_buffer1`` (the baseline, :func:`~step_sim.calibrate.trial.run_trial`) and from each
slot of ``pack_buffer3`` with two equal boxes beside it. The table's ``slot`` block holds,
per face and slot, the mean over the boxes placed in both runs of (slot seconds - alone
seconds), with its 95 % bootstrap interval; the ``table`` cost model adds it to the face x
surface (x mass class) mean of an item standing in that buffer slot
(``step_sim.packing.costs``). The surface is left out of the slot trials: it changes the
seal, which the pick's place on the belt does not.
"""

from __future__ import annotations

import time
from collections import OrderedDict

import numpy as np

from step_sim.bins import PAPER_BIN

SLOT_TASK = "pack_buffer3"
"""The episodes' cell, whose slots the term prices."""

N_SLOTS = 3
"""Slots of :data:`SLOT_TASK`'s conveyor (the grid's buffer positions 0..2)."""

_ENVS: OrderedDict = OrderedDict()


def slot_plan(boxes: int, seed: int, bin_name: str = PAPER_BIN) -> list[dict]:
    """Per face, ``boxes`` trials of the default main plan (``plan_trials(20, 0)`` on the
    bin ``bin_name``: surface 0, level 0, no low boxes),
    sampled with a generator per face; each trial appears once per run: ``slot`` None
    (alone, on pack_buffer1) and 0..2."""
    from step_sim.calibrate.plan import FACES, plan_trials
    from step_sim.errors import ConfigError

    if isinstance(boxes, bool) or not isinstance(boxes, int) or boxes < 1:
        raise ConfigError(f"slot boxes {boxes!r} must be an integer >= 1")
    pool = plan_trials(20, 0, bin_name=bin_name)
    pool = [t for t in pool if t["category"] == 0 and t["level"] == 0]
    pool = [t for t in pool if "size_class" not in t]  # not the one-cell-high boxes
    out = []
    for fi, face in enumerate(FACES):
        faced = [t for t in pool if t["face"] == face]
        if len(faced) < boxes:
            raise ConfigError(f"slot boxes {boxes} exceeds the {len(faced)} {face} trials")
        rng = np.random.default_rng([seed, fi])
        for b, k in enumerate(sorted(rng.choice(len(faced), boxes, replace=False).tolist())):
            base = {**faced[k], "box": b}
            out += [{**base, "slot": s} for s in (None, *range(N_SLOTS))]
    return out


def _env(dims, bin_name: str):
    """A pack_buffer3 cell laid out for ``bin_name`` with three boxes of ``dims``
    (surface 0), cached per size and bin."""
    from step_sim import sim
    from step_sim.sim.layout import layout_for

    key = (*(int(d) for d in dims), bin_name)
    if key not in _ENVS:
        specs = [sim.BoxSpec(i, key[:3], dict.fromkeys(sim.FACES, 0)) for i in range(N_SLOTS)]
        _ENVS[key] = sim.load(SLOT_TASK, 0, specs=specs, layout=layout_for(bin_name))
        while len(_ENVS) > 4:
            _ENVS.popitem(last=False)
    return _ENVS[key]


def run_slot_trial(trial: dict) -> dict:
    """One run of a slot trial: alone (``slot`` None) or from its slot of pack_buffer3."""
    from step_sim.calibrate.plan import trial_bin
    from step_sim.calibrate.trial import execute_trial, run_trial

    if trial["slot"] is None:
        r = run_trial(trial)
        return {**trial, "total_s": r["total_s"], "reorient_s": r["reorient_s"],
                "outcome": r["outcome"], "wall_s": r["wall_s"]}  # fmt: skip
    t0 = time.time()
    m, _ = execute_trial(_env(trial["dims"], trial_bin(trial)), trial, trial["slot"])
    return {**trial, "total_s": m.total_s, "reorient_s": m.reorient_s,
            "outcome": m.outcome.value, "wall_s": time.time() - t0}  # fmt: skip


def slot_block(results: list[dict], seed: int, wall_s: float) -> dict:
    """The table's ``slot`` block from the runs of :func:`slot_plan`: per face, the mean
    paired difference (slot - alone, seconds) per slot, its interval and pair count."""
    from step_sim.calibrate.plan import FACES
    from step_sim.control.outcome import Outcome
    from step_sim.stats import bootstrap_mean

    PLACED = Outcome.PLACED.value
    runs = {(r["face"], r["box"], r["slot"]): r for r in results}
    add, ci, n = {}, {}, {}
    for face in FACES:
        boxes = sorted({b for f, b, _ in runs if f == face})
        add[face], ci[face], n[face] = [], [], []
        for s in range(N_SLOTS):
            diffs = []
            for b in boxes:
                alone, here = runs.get((face, b, None)), runs.get((face, b, s))
                if alone and here and alone["outcome"] == here["outcome"] == PLACED:
                    diffs.append(here["total_s"] - alone["total_s"])
            iv = bootstrap_mean(diffs, seed=0) if diffs else None
            add[face].append(round(iv.value, 3) if iv else 0.0)
            ci[face].append([round(iv.lo, 3), round(iv.hi, 3)] if iv else None)
            n[face].append(len(diffs))
    return {"task": SLOT_TASK, "add": add, "ci95": ci, "n": n,
            "source": {"boxes": len({(f, b) for f, b, _ in runs}), "seed": seed,
                       "runs": len(results), "wall_s": round(wall_s, 1)}}  # fmt: skip


def calibrate_slots(
    boxes: int, seed: int, workers: int = 2, ray=None, log=print, bin_name: str = PAPER_BIN
):
    """Run :func:`slot_plan` on a backend -> (``slot`` block, run results)."""
    from step_sim.calibrate.run import run_plan

    plan = slot_plan(boxes, seed, bin_name)
    plan.sort(key=lambda t: (t["dims"], t["slot"] is not None, t["face"], t["box"]))
    results, wall, commit = run_plan(plan, run_slot_trial, "slot runs", workers, ray, log)
    block = slot_block(results, seed, wall)
    block["source"]["commit"] = commit
    if bin_name != PAPER_BIN:
        block["source"]["bin"] = bin_name
    return block, results


def write_slot_outputs(table: dict, runs: list[dict], out) -> tuple:
    """Write ``table`` (with its ``slot`` block) to ``out``, the slot runs beside it
    (``<stem>_slot_trials.json``) and their report (``<stem>_slot_report.md``)."""
    from step_sim.calibrate.run import write_term_outputs

    return write_term_outputs(table, runs, out, "slot", slot_report(table["slot"]))


def slot_report(block: dict) -> str:
    """The ``slot`` block as markdown: per face and slot, the addend with its interval."""
    from step_sim.calibrate.plan import FACES

    src = block.get("source", {})
    lines = [
        f"# Conveyor-slot term ({block['task']})",
        "",
        f"{src.get('boxes', '?')} boxes ({src.get('runs', '?')} runs, seed {src.get('seed', '?')}, "
        f"{src.get('wall_s', '?')} s wall, commit {src.get('commit', '?')}). Seconds added to "
        "an action picked from each belt slot, against the same trial alone on pack_buffer1: "
        "mean paired difference [95 % bootstrap interval] (pairs).",
        "",
        "| face | " + " | ".join(f"slot {s}" for s in range(N_SLOTS)) + " |",
        "|---|" + "---|" * N_SLOTS,
    ]
    for face in FACES:
        cells = []
        for s in range(N_SLOTS):
            ci = block["ci95"][face][s]
            iv = f" [{ci[0]:+.2f}, {ci[1]:+.2f}]" if ci else ""
            cells.append(f"{block['add'][face][s]:+.2f}{iv} ({block['n'][face][s]})")
        lines.append(f"| {face} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"

"""The physics block of an episode record (``"sim"``), checked from the JSON alone.

:func:`validate_record` (``records.py``) replays the grid; this module checks what a
closed-loop episode adds, so that a tampered or torn physics record is refused instead of
counted (``step-sim validate``, ``calibrate --height-from``, every reader of stored
episodes):

* a record whose ``cost_model`` is ``measured`` has a ``sim`` object, and a ``sim``
  object has its ``actions`` list;
* every number is finite and, where it is a time, a distance, an angle, a mass or a
  count, ``>= 0`` (``total_s``, ``reorient_s``, ``transport_s``, ``retry_s``,
  ``planned_s``, ``sim_s``, ``wall_s``, ``retries``, ...);
* every box is accounted for: each action's item is placed or removed (once: one action
  per item), each placement has its action and the action's measured ``total_s`` as its
  ``time_cost``, a removed item with an action costs that action's ``total_s``, one
  without an action went down the reject lane (``sim.diverted`` / ``sim.filtered``) and
  costs nothing; an action with ``outcome`` ``placed`` is a placement, any other outcome
  a removal; ``sim.outcomes`` counts the actions' outcomes, ``sim.obstacles`` the removed
  items with a block;
* the lists of items (``diverted``, ``filtered``, ``disturbed``, ``moved_outside``) name
  items of the record, and the removed or placed ones they must.

The block of a ``removed`` or ``obstacles`` entry must also fit its item
(:func:`check_block_fits`): a box voxelized outward spans at most ``ceil(diagonal) + 1``
cells along any axis (a tilted box may block its columns up to the bin top).
Pure standard library (the packing core's rules).
"""

from __future__ import annotations

import math

from step_sim.checks import integer, number
from step_sim.errors import RecordError
from step_sim.files import expect
from step_sim.packing.faces import FACES

ACTION_SECONDS = ("total_s", "reorient_s", "transport_s", "retry_s", "planned_s")
"""Seconds an action may carry (``total_s`` required), each finite and >= 0."""
ACTION_NONNEGATIVE = ("settle_mm", "settle_xy_mm", "tilt_deg", "mass_kg", "safety_factor")
"""Other finite, non-negative numbers of an action (optional)."""
ACTION_COUNTS = ("retries", "level", "start_level", "slot", "surface")
"""Integers >= 0 of an action (optional)."""
SIM_SECONDS = ("sim_s", "wall_s", "rejected_s", "unassigned_s", "belt_rest_s")
"""Seconds of the episode (optional), finite and >= 0."""
ITEM_LISTS = ("diverted", "filtered", "disturbed", "moved_outside")
"""Lists of item ids in the block."""
COST_TOL = 2e-3
"""Seconds a placement's ``time_cost`` may differ from its action's ``total_s`` (both are
rounded to 4 decimals, the action after the refusals' time is added)."""


def _fail(msg: str):
    raise RecordError(f"invalid episode record: {msg}")


def _id(value, where: str, n_items: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < n_items:
        _fail(f"{where} {value!r} is not an item id of 'items' (0..{n_items - 1})")
    return value


def check_block_fits(block, dims, bin_size, where: str) -> None:
    """RecordError unless ``block`` (``[[x0, y0, z0], [x1, y1, z1]]``, already checked to
    lie in the bin) could be the outward voxelization of a box of ``dims`` cells."""
    reach = math.ceil(math.sqrt(sum(d * d for d in dims))) + 1
    lo, hi = block
    for axis, name in enumerate("xyz"):
        span = hi[axis] - lo[axis]
        if axis == 2 and hi[2] == bin_size[2]:
            continue  # a tilted box blocks its columns up to the bin top
        if span > reach:
            _fail(
                f"{where} block {block} spans {span} cells in {name}; item dims "
                f"{list(dims)} reach at most {reach}"
            )


def _check_closed(rec: dict, closed, n_items: int, handled: set) -> None:
    """``sim.closed``: the head box the bin was closed on, under ``head-fits-nowhere``
    only, still on the belt (neither placed nor removed), with the one reason."""
    from step_sim.packing.end_rules import CLOSED_REASON, EndRule

    closed = expect(closed, "sim.closed", dict, RecordError)
    rule = (rec.get("env") or {}).get("end_rule", EndRule.NONE_FITS.value)
    if rule != EndRule.HEAD_FITS_NOWHERE.value:
        _fail(f"sim.closed needs env.end_rule {EndRule.HEAD_FITS_NOWHERE.value!r}, not {rule!r}")
    iid = _id(closed.get("item"), "sim.closed item", n_items)
    if iid in handled:
        _fail(f"sim.closed item {iid} was placed or removed; the bin closes on a box on the belt")
    if closed.get("reason") != CLOSED_REASON:
        _fail(f"sim.closed reason {closed.get('reason')!r}; allowed: {CLOSED_REASON!r}")


def check_sim(rec: dict, dims: list, placements: list, removed: list) -> None:
    """RecordError naming the first problem of ``rec["sim"]`` (see the module docstring).
    ``dims``: each item's dims by id; ``placements`` / ``removed``: the record's checked
    lists."""
    measured = rec["cost_model"].get("name") == "measured"
    if "sim" not in rec:
        if measured:
            _fail("cost model 'measured' needs the physics block 'sim'")
        return
    sim = expect(rec["sim"], "sim", dict, RecordError)
    actions = expect(sim.get("actions"), "sim.actions", list, RecordError)
    n_items = len(dims)
    if "task" in sim:
        expect(sim["task"], "sim.task", str, RecordError)
    if "cell_m" in sim:
        number(sim["cell_m"], "sim.cell_m", lo=0.0, lo_open=True, error=RecordError)
    if "seal_scale" in sim:
        number(sim["seal_scale"], "sim.seal_scale", lo=0.0, lo_open=True, error=RecordError)
    for key in SIM_SECONDS:
        if sim.get(key) is not None:
            number(sim[key], f"sim.{key}", lo=0.0, error=RecordError)
    acted: dict[int, dict] = {}
    for j, a in enumerate(actions):
        where = f"sim.actions[{j}]"
        expect(a, where, dict, RecordError)
        if "item" not in a or "total_s" not in a:
            _fail(f"{where} needs 'item' and 'total_s'")
        iid = _id(a["item"], f"{where} item", n_items)
        if iid in acted:
            _fail(f"{where} item {iid} has a second action")
        acted[iid] = a
        for key in ACTION_SECONDS + ACTION_NONNEGATIVE:
            if a.get(key) is not None:
                number(a[key], f"{where}.{key}", lo=0.0, error=RecordError)
        for key in ACTION_COUNTS:
            if a.get(key) is not None:
                integer(a[key], f"{where}.{key}", lo=0, error=RecordError)
        for key in ("outcome", "status", "reason"):
            if a.get(key) is not None:
                expect(a[key], f"{where}.{key}", str, RecordError)
        if a.get("face") is not None and a["face"] not in FACES:
            _fail(f"{where} face {a['face']!r}; allowed: {', '.join(FACES)}")
    placed = {p["item"]: p for p in placements}
    gone = {r["item"]: r for r in removed}
    lists = {}
    for key in ITEM_LISTS:
        values = expect(sim.get(key, []), f"sim.{key}", list, RecordError)
        lists[key] = {_id(v, f"sim.{key} item", n_items) for v in values}
    lane = lists["diverted"] | lists["filtered"]
    for iid, a in acted.items():
        total = float(a["total_s"])
        entry = placed.get(iid) or gone.get(iid)
        if entry is None:
            _fail(f"sim action of item {iid} is neither placed nor removed: a box is missing")
        if abs(float(entry["time_cost"]) - total) > COST_TOL:
            kind = "placement" if iid in placed else "removed entry"
            _fail(f"{kind} of item {iid} costs {entry['time_cost']} s, its action {total} s")
        outcome = a.get("outcome")
        if outcome is not None and (outcome == "placed") != (iid in placed):
            kind = "placed" if iid in placed else "removed"
            _fail(f"item {iid} is {kind} but its action's outcome is {outcome!r}")
    for iid in placed:
        if iid not in acted:
            _fail(f"placement of item {iid} has no sim action: a box is unaccounted for")
    for iid, r in gone.items():
        if iid in acted:
            continue
        if iid not in lane:
            _fail(f"removed item {iid} has no sim action and was not diverted or filtered")
        if float(r["time_cost"]) != 0.0:
            _fail(f"removed item {iid} went down the reject lane but costs {r['time_cost']} s")
    for iid in lane:
        if iid not in gone:
            _fail(f"item {iid} is listed as diverted / filtered but not removed")
    for key in ("disturbed", "moved_outside"):
        for iid in lists[key]:
            if iid not in placed:
                _fail(f"sim.{key} item {iid} is not placed")
    _check_counts(sim, actions, removed, lane)
    if "closed" in sim:
        _check_closed(rec, sim["closed"], n_items, set(placed) | set(gone))
    rejected = expect(sim.get("rejected", []), "sim.rejected", list, RecordError)
    for j, r in enumerate(rejected):
        expect(r, f"sim.rejected[{j}]", dict, RecordError)
        if "item" in r:
            _id(r["item"], f"sim.rejected[{j}] item", n_items)
        if r.get("sim_s") is not None:
            number(r["sim_s"], f"sim.rejected[{j}].sim_s", lo=0.0, error=RecordError)
    poses = sim.get("final_poses")
    if poses is not None:
        expect(poses, "sim.final_poses", dict, RecordError)
        for key, pose in poses.items():
            if not key.isdigit() or int(key) >= n_items:
                _fail(f"sim.final_poses key {key!r} is not an item id")
            if not isinstance(pose, list) or len(pose) != 7:
                _fail(f"sim.final_poses[{key!r}] must be [x, y, z, qw, qx, qy, qz]")
            for c in pose:
                number(c, f"sim.final_poses[{key!r}]", error=RecordError)


def _check_counts(sim: dict, actions: list, removed: list, lane: set) -> None:
    """``sim.outcomes``, ``obstacles`` and ``outside_bin`` agree with the entries."""
    outcomes = sim.get("outcomes")
    if outcomes is not None:
        expect(outcomes, "sim.outcomes", dict, RecordError)
        counted = {}
        for a in actions:
            if a.get("outcome") is not None:
                counted[a["outcome"]] = counted.get(a["outcome"], 0) + 1
        for name, n in outcomes.items():
            integer(n, f"sim.outcomes.{name}", lo=0, error=RecordError)
            if counted and n != counted.get(name, 0):
                _fail(f"sim.outcomes.{name} is {n}, the actions hold {counted.get(name, 0)}")
        for name, n in counted.items():
            if name not in outcomes:
                _fail(f"sim.outcomes lacks {name!r} ({n} action(s))")
    if sim.get("obstacles") is not None:
        n = integer(sim["obstacles"], "sim.obstacles", lo=0, error=RecordError)
        want = sum(1 for r in removed if r["block"] is not None)
        if n != want:
            _fail(f"sim.obstacles is {n}, but {want} removed item(s) left a block")
    if sim.get("outside_bin") is not None:
        n = integer(sim["outside_bin"], "sim.outside_bin", lo=0, error=RecordError)
        want = sum(1 for r in removed if r["block"] is None and r["item"] not in lane)
        if n != want:
            _fail(f"sim.outside_bin is {n}, but {want} removed item(s) left no block")

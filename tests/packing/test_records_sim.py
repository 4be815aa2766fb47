"""The physics block of a record is checked (packing/records_sim.py): tampered records that
replayed on the grid used to pass as valid (issue 31, rows 3, 4, 13 and 16)."""

from __future__ import annotations

import pytest

from step_sim.errors import RecordError
from step_sim.packing import load_records, validate_record

from .helpers import edited, reorient_space_record

PHYSICS = "experiments/results/physics_runs_r7/reorient-space/e000.json"
"""A stored closed-loop episode whose last removed box (item 25, 3 x 2 x 1) left a block
after the last placement."""


@pytest.fixture(scope="module")
def physics():
    (rec,) = load_records(PHYSICS)
    validate_record(rec)
    return rec


@pytest.fixture(scope="module")
def grid():
    return reorient_space_record(5)


def _removed_cost(r):
    entry = r["removed"][0]
    r["total_time"] += -1000 - entry["time_cost"]
    entry["time_cost"] = -1000


def _whole_bin(r):
    entry = next(e for e in r["removed"] if e["item"] == 25)
    entry["block"] = [[0, 0, 0], [10, 10, 10]]


def _cost_apart(r):
    p = r["placements"][0]
    p["time_cost"] += 100.0
    r["total_time"] += 100.0


def _box_missing(r):
    waiting = len(r["items"]) - 1  # in the buffer when the episode ended: no action
    r["sim"]["actions"][-1]["item"] = waiting


def _closed(item=None, reason=None, rule="head-fits-nowhere"):
    """Edit: the bin closed on a head box (default the last item, still in the buffer)."""
    from step_sim.packing.end_rules import CLOSED_REASON

    def edit(r):
        r["env"]["end_rule"] = rule
        iid = len(r["items"]) - 1 if item is None else item(r)
        r["sim"]["closed"] = {"item": iid, "reason": reason or CLOSED_REASON}

    return edit


PHYSICS_CASES = {
    "closed under none-fits": (
        _closed(rule="none-fits"),
        "sim.closed needs env.end_rule 'head-fits-nowhere', not 'none-fits'",
    ),
    "closed on a placed box": (
        _closed(item=lambda r: r["placements"][0]["item"]),
        "was placed or removed; the bin closes on a box on the belt",
    ),
    "closed for another reason": (_closed(reason="tired"), "sim.closed reason 'tired'"),
    "removed time_cost -1000": (_removed_cost, "time_cost -1000 must be >= 0"),
    "removed block covers the bin": (_whole_bin, r"spans 10 cells in x; item dims \[3, 2, 1\]"),
    "action total_s -500": (
        lambda r: r["sim"]["actions"][0].update(total_s=-500),
        r"sim.actions\[0\].total_s -500 must be >= 0",
    ),
    "sim deleted": (lambda r: r.pop("sim"), "'measured' needs the physics block 'sim'"),
    "sim a string": (lambda r: r.update(sim="x"), "sim 'x' must be an object"),
    "action of a box never placed": (_box_missing, "neither placed nor removed: a box is"),
    "placement cost is not its action's": (_cost_apart, r"costs \d+\.?\d* s, its action"),
    "outcome count": (
        lambda r: r["sim"]["outcomes"].update(placed=r["sim"]["outcomes"]["placed"] + 1),
        "sim.outcomes.placed is",
    ),
    "seal scale 0": (lambda r: r["sim"].update(seal_scale=0), "sim.seal_scale 0 must be > 0"),
    "diverted item not removed": (
        lambda r: r["sim"]["diverted"].append(r["placements"][0]["item"]),
        "diverted / filtered but not removed",
    ),
}


@pytest.mark.parametrize("case", sorted(PHYSICS_CASES))
def test_a_tampered_physics_block_is_refused(physics, case):
    edit, message = PHYSICS_CASES[case]
    with pytest.raises(RecordError, match=message):
        validate_record(edited(physics, edit))


def _negative_costs(r, name):
    r["cost_model"] = {"name": name}
    for p in r["placements"]:
        p["time_cost"] = -5
    r["total_time"] = -5.0 * len(r["placements"])


def test_grid_records_need_known_cost_models_and_non_negative_costs(grid):
    with pytest.raises(RecordError, match="time_cost -5 must be >= 0"):
        validate_record(edited(grid, lambda r: _negative_costs(r, "table")))
    with pytest.raises(RecordError, match="'measured' needs the physics block 'sim'"):
        validate_record(edited(grid, lambda r: r.update(cost_model={"name": "measured"})))
    with pytest.raises(RecordError, match="cost_model name 'nope'; allowed: assigned, table"):
        validate_record(edited(grid, lambda r: r.update(cost_model={"name": "nope"})))


def _obstacle(r, item):
    p = r["placements"][-1]
    r["obstacles"] = [
        {"item": item, "after": len(r["placements"]), "block": [[0, 0, 9], [1, 1, 10]]}
    ]
    return p


FIELD_CASES = {
    "item id a list": (lambda r: r["items"][0].update(id=[0]), r"items\[0\] id \[0\] must be"),
    "item id a string": (lambda r: r["items"][0].update(id="0"), r"items\[0\] id '0' must be"),
    "item id a float": (lambda r: r["items"][0].update(id=1.7), r"items\[0\] id 1.7 must be"),
    "surface a float": (
        lambda r: r["items"][0]["surfaces"].update(top=1.0),
        r"items\[0\] surfaces .* must map",
    ),
    "obstacle item an object": (lambda r: _obstacle(r, {}), r"obstacles\[0\] item \{\} was not"),
    "preference strings": (
        lambda r: r.update(preference=["a", None]),
        r"preference \['a', None\] must be two numbers",
    ),
    "preference off the simplex": (lambda r: r.update(preference=[5, -3]), "must be >= 0"),
    "size an integer": (lambda r: r["placements"][0].update(size=5), "size 5 does not match"),
}


@pytest.mark.parametrize("case", sorted(FIELD_CASES))
def test_mistyped_fields_are_refused_in_one_line(grid, case):
    edit, message = FIELD_CASES[case]
    with pytest.raises(RecordError, match=message):
        validate_record(edited(grid, edit))


def test_every_stored_physics_record_still_validates(physics):
    # the stricter rules hold for what the closed loop writes (one per store checked here)
    for path in (
        "experiments/results/physics_runs/reorient-space/e001.json",
        "experiments/results/physics_runs_r21/step/e016.json",
    ):
        for rec in load_records(path):
            validate_record(rec)


def test_a_bin_closed_on_its_head_box_validates(physics):
    validate_record(edited(physics, _closed()))

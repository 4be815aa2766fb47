"""The cost table's optional ``slot`` block (costs_slot.py): an action priced by the belt
slot its item stands in, which is the item's buffer position."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest

from step_sim.errors import RecordError
from step_sim.packing import FACES, PackingEnv, TableCost, make_item
from step_sim.packing.costs_slot import slot_term

ADD = {f: [-1.0 - i, 0.5 * i, 2.0 + i] for i, f in enumerate(FACES)}


def _table(add=None) -> dict:
    faces = {f: {str(c): {"mean": 5.0 + i + c} for c in range(3)} for i, f in enumerate(FACES)}
    t = {"schema": "step-sim.costs/1", "units": "s", "scale": 20.0, "faces": faces}
    if add is not None:
        t["slot"] = {"task": "pack_buffer3", "add": copy.deepcopy(add)}
    return t


def test_the_slot_addend_is_added_for_the_items_buffer_slot():
    plain, slotted = TableCost(_table()), TableCost(_table(ADD))
    item = make_item(0, (2, 3, 4), dict(zip(FACES, [0, 1, 2, 0, 1], strict=True)))
    for face in FACES:
        base = plain.time_cost(item, face)
        assert slotted.time_cost(item, face) == base  # no slot asked: no addend
        for s in range(3):
            assert slotted.time_cost(item, face, slot=s) == pytest.approx(base + ADD[face][s])
        assert slotted.time_cost(item, face, slot=3) == base  # past the belt's slots
    assert slotted.describe()["slot"]["add"] == ADD


def test_a_negative_total_is_clipped_to_zero():
    add = {f: [-100.0, 0.0, 0.0] for f in FACES}
    item = make_item(0, (1, 1, 1))
    assert TableCost(_table(add)).time_cost(item, "top", slot=0) == 0.0


def test_env_time_costs_follow_the_buffer_slot(tmp_path):
    plain, slotted = tmp_path / "plain.json", tmp_path / "slot.json"
    plain.write_text(json.dumps(_table()))
    slotted.write_text(json.dumps(_table(ADD)))
    a = PackingEnv(buffer_size=3, cost_model=f"table:{plain}")
    b = PackingEnv(buffer_size=3, cost_model=f"table:{slotted}")
    seen = set()
    for seed in range(3):
        oa, _ = a.reset(seed=seed)
        ob, _ = b.reset(seed=seed)
        for _ in range(4):  # items move down the buffer as the ones before them leave
            for slot in range(len(a.buffer)):
                for j, face in enumerate(FACES):
                    ca, cb = oa["time_costs"][slot * 5 + j, 0], ob["time_costs"][slot * 5 + j, 0]
                    assert cb == pytest.approx(ca + ADD[face][slot], abs=1e-5)
                    seen.add(slot)
            act = int(np.flatnonzero(oa["action_mask"])[0])
            oa, *_ = a.step(act)
            ob, *_ = b.step(act)
    assert seen == {0, 1, 2}


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda b: b["add"].pop("top"), "exactly the faces"),
        (lambda b: b["add"].__setitem__("top", []), "non-empty list"),
        (lambda b: b["add"].__setitem__("top", [1.0, "x", 2.0]), "slot.add.top"),
        (lambda b: b["add"].__setitem__("top", [1.0, float("nan"), 2.0]), "slot.add.top"),
        (lambda b: b["add"].__setitem__("top", [1.0, 2.0]), "one length"),
    ],
)
def test_bad_slot_blocks_are_one_line_errors(edit, message):
    t = _table(ADD)
    edit(t["slot"])
    with pytest.raises(RecordError, match=message) as info:
        TableCost(t)
    assert "\n" not in str(info.value)
    assert slot_term(_table()) is None  # a table without the block has no slot term

"""The cost table's optional ``low_box_faces`` block (costs.py): side faces of boxes one
cell high priced apart."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest

from step_sim.errors import RecordError
from step_sim.packing import FACES, PackingEnv, TableCost

SHIPPED = Path(__file__).resolve().parents[2] / "assets" / "costs" / "measured.json"


def _table() -> dict:
    faces = {f: {str(c): {"mean": 5.0 + i + c} for c in range(3)} for i, f in enumerate(FACES)}
    return {"schema": "step-sim.costs/1", "units": "s", "scale": 20.0, "faces": faces}


def _low(table: dict) -> dict:
    t = copy.deepcopy(table)
    t["low_box_faces"] = {
        "max_h_cells": 1,
        "faces": {f: {str(c): {"mean": 60.0 + c} for c in range(3)} for f in ("left", "right")},
    }
    return t


def test_env_time_costs_change_only_for_listed_faces_of_low_boxes(tmp_path):
    plain, low = tmp_path / "plain.json", tmp_path / "low.json"
    plain.write_text(json.dumps(_table()))
    low.write_text(json.dumps(_low(_table())))
    a = PackingEnv(buffer_size=5, cost_model=f"table:{plain}")
    b = PackingEnv(buffer_size=5, cost_model=f"table:{low}")
    changed = unchanged = 0
    for seed in range(6):
        oa, _ = a.reset(seed=seed)
        ob, _ = b.reset(seed=seed)
        for slot, item in enumerate(a.buffer):
            for j, face in enumerate(FACES):
                ca, cb = oa["time_costs"][slot * 5 + j, 0], ob["time_costs"][slot * 5 + j, 0]
                if face in ("left", "right") and item.dims[2] == 1:
                    assert cb == pytest.approx(60.0 + item.surfaces[face]) and cb != ca
                    changed += 1
                else:
                    assert cb == ca
                    unchanged += 1
    assert changed > 0 and unchanged > 0
    assert TableCost(_low(_table())).scale == 20.0  # the scale stays the file's


def test_old_tables_load_and_bad_blocks_are_refused():
    assert TableCost(json.loads(SHIPPED.read_text())).scale > 0
    assert TableCost(_table()).low is None
    bad = _low(_table())
    del bad["low_box_faces"]["max_h_cells"]
    with pytest.raises(RecordError, match="low_box_faces"):
        TableCost(bad)
    bad = _low(_table())
    bad["low_box_faces"]["faces"]["side"] = {"0": {"mean": 1.0}}
    with pytest.raises(Exception, match="side"):
        TableCost(bad)
    bad = _low(_table())
    bad["low_box_faces"]["faces"]["left"]["0"]["mean"] = -1.0
    with pytest.raises(RecordError, match="must be >= 0"):
        TableCost(bad)
    assert np.isfinite(TableCost(_low(_table())).scale)

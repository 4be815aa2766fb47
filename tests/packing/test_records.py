import copy
import json

import numpy as np
import pytest

from step_sim.errors import RecordError
from step_sim.packing import load_records, validate_record, write_record

from .helpers import edited, reorient_space_record


@pytest.fixture(scope="module")
def record():
    return reorient_space_record(11, (1.0, 0.0))


CASES = {
    "schema": (lambda r: r.update(schema="x"), "schema"),
    "missing key": (lambda r: r.pop("total_time"), "missing key 'total_time'"),
    "unknown face": (lambda r: r["placements"][0].update(face="bottom"), "unknown face 'bottom'"),
    "size mismatch": (
        lambda r: r["placements"][0].update(size=[9, 9, 9]),
        "does not match item dims",
    ),
    "out of bounds": (
        lambda r: r["placements"][0].update(position=[9, 9, 0]),
        "leaves the bin",
    ),
    "overlap": (
        lambda r: r["placements"][1].update(position=r["placements"][0]["position"]),
        "overlaps|floats|support",
    ),
    "floating": (
        lambda r: r["placements"][0]["position"].__setitem__(2, 3),
        "floats",
    ),
    "placed twice": (
        lambda r: r["placements"][1].update(item=r["placements"][0]["item"]),
        "placed twice|not in the buffer",
    ),
    "outside buffer window": (
        lambda r: r["placements"][0].update(item=len(r["items"]) - 1),
        "buffer window",
    ),
    "utilization": (lambda r: r.update(utilization=r["utilization"] + 0.01), "utilization"),
    "total time": (lambda r: r.update(total_time=r["total_time"] + 1), "total_time"),
    "time cost": (lambda r: r["placements"][2].update(time_cost=99.0), "assigned cost"),
    "bad dims": (lambda r: r["items"][0].update(dims=[0, 1, 1]), "positive integers"),
    "bad surfaces": (lambda r: r["items"][0]["surfaces"].pop("top"), "surfaces"),
    "item ids": (lambda r: r["items"][1].update(id=7), "stream order"),
    "not a dict": (lambda r: r["placements"].__setitem__(0, 3), "needs 'item'"),
    "NaN utilization": (lambda r: r.update(utilization=float("nan")), "NaN and infinity"),
    "NaN total time": (lambda r: r.update(total_time=float("nan")), "NaN and infinity"),
    "inf deep inside": (
        lambda r: r["cost_model"].update(scale=float("inf")),
        r"\['cost_model'\]\['scale'\] is inf",
    ),
    "float position": (
        lambda r: r["placements"][0].update(position=[0.0, 0, 0]),
        "three integers",
    ),
    "string rotated": (lambda r: r["placements"][0].update(rotated="no"), "true or false"),
    "integer rotated": (lambda r: r["placements"][0].update(rotated=0), "true or false"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_validator_rejects_hand_made_bad_records(record, case):
    edit, msg = CASES[case]
    with pytest.raises(RecordError, match=msg):
        validate_record(edited(record, edit))


def _hand_made(second_position):
    """A 4x4x4 bin: a 1x1x1 cube in the corner, then a 3x3x1 slab on top of it."""
    surf = dict.fromkeys(["top", "front", "back", "left", "right"], 0)
    return {
        "schema": "step-sim.episode/1",
        "bin_size": [4, 4, 4],
        "buffer_size": 1,
        "seed": 0,
        "policy": "hand",
        "preference": [1.0, 0.0],
        "cost_model": {"name": "assigned"},
        "items": [
            {"id": 0, "dims": [1, 1, 1], "surfaces": surf},
            {"id": 1, "dims": [3, 3, 1], "surfaces": surf},
        ],
        "placements": [
            {
                "item": 0,
                "face": "top",
                "rotated": False,
                "position": [0, 0, 0],
                "size": [1, 1, 1],
                "time_cost": 0.0,
            },
            {
                "item": 1,
                "face": "top",
                "rotated": False,
                "position": second_position,
                "size": [3, 3, 1],
                "time_cost": 0.0,
            },
        ],
        "utilization": 10 / 64,
        "total_time": 0.0,
    }


def test_validator_rejects_unsupported():
    validate_record(_hand_made([1, 0, 0]))  # on the floor: fine
    with pytest.raises(RecordError, match="placement 1: .*support rule"):
        validate_record(_hand_made([0, 0, 1]))  # 1 of 9 cells, centre far from it


def test_write_and_load(tmp_path, record):
    write_record(tmp_path / "one.json", record)
    assert load_records(tmp_path / "one.json") == [json.loads(json.dumps(record))]
    write_record(tmp_path / "many.json", [record, record])
    assert len(load_records(tmp_path / "many.json")) == 2
    (tmp_path / "bad.json").write_text("[1, 2]")
    with pytest.raises(RecordError, match="expected a record"):
        load_records(tmp_path / "bad.json")
    with pytest.raises(RecordError, match="does not exist"):
        load_records(tmp_path / "none.json")


def test_extra_keys_allowed(record):
    r = copy.deepcopy(record)
    r["notes"] = {"task": "x"}
    validate_record(r)
    r["sim"] = {"task": "x"}  # the physics block is no extra: it is checked
    with pytest.raises(RecordError, match="sim.actions None must be a list"):
        validate_record(r)
    assert np.isclose(r["utilization"], sum(np.prod(p["size"]) for p in r["placements"]) / 1000)


def test_load_refuses_nan_in_the_file(tmp_path, record):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(record).replace('"utilization": ', '"utilization": NaN, "x": '))
    with pytest.raises(RecordError, match="NaN is not JSON"):
        load_records(path)


def test_write_refuses_nan(tmp_path, record):
    with pytest.raises(RecordError, match="not strict JSON"):
        write_record(tmp_path / "r.json", {**record, "utilization": float("nan")})
    assert not (tmp_path / "r.json").exists()

import json
import re

import pytest

from step_sim.errors import ConfigError, RecordError, UnknownNameError
from step_sim.packing import AssignedCost, TableCost, make_cost_model, make_item
from step_sim.packing.faces import FACES


def _item(cat):
    return make_item(0, (1, 2, 3), dict.fromkeys(FACES, cat))


@pytest.mark.parametrize(
    "face, reorient", [("top", 0), ("front", 1), ("left", 2), ("right", 2), ("back", 3)]
)
@pytest.mark.parametrize("cat, surface", [(0, 0), (1, 2), (2, 4)])
def test_assigned_costs(face, reorient, cat, surface):
    cm = AssignedCost()
    assert cm.time_cost(_item(cat), face, False, (0, 0, 0)) == reorient + surface
    assert cm.scale == 7.0 and cm.describe()["name"] == "assigned"


def _table(**extra):
    faces = {
        f: {str(c): {"mean": 1.0 + i + 10 * c, "std": 0.1, "n": 5} for c in range(3)}
        for i, f in enumerate(FACES)
    }
    return {"schema": "step-sim.costs/1", "units": "s", "faces": faces, **extra}


def test_table_reads_means_and_scale(tmp_path):
    p = tmp_path / "costs.json"
    p.write_text(json.dumps(_table(unknown_key={"ignored": True})))
    cm = make_cost_model(str(p))
    assert isinstance(cm, TableCost)
    assert cm.time_cost(_item(2), "left") == 1.0 + 3 + 20
    assert cm.scale == 1.0 + 4 + 20  # largest mean when the file gives no scale
    assert make_cost_model(f"table:{p}").scale == cm.scale
    p.write_text(json.dumps(_table(scale=30.0)))
    assert make_cost_model(str(p)).scale == 30.0
    assert cm.describe()["name"] == "table"


def test_table_optional_terms():
    t = TableCost(
        _table(
            size_class={"edges": [4, 10], "add": [0.0, 1.0, 2.0]},
            distance={"origin": [0, 0], "per_cell": 1.0},
        )
    )
    it = make_item(0, (1, 2, 3), dict.fromkeys(FACES, 0))  # volume 6 -> class 1
    assert t.time_cost(it, "top", False, None) == pytest.approx(1.0 + 1.0)
    # footprint (1, 2) at (3, 4): centre (3.5, 5) is 6.1033 cells from the origin
    assert t.time_cost(it, "top", False, (3, 4, 0)) == pytest.approx(2.0 + (3.5**2 + 25) ** 0.5)


def test_table_errors(tmp_path):
    with pytest.raises(RecordError, match="schema"):
        TableCost({"schema": "nope"})
    bad = _table()
    del bad["faces"]["back"]
    with pytest.raises(RecordError, match="faces"):
        TableCost(bad)
    bad = _table()
    bad["faces"]["top"]["1"] = {"std": 1}
    with pytest.raises(RecordError, match="'mean'"):
        TableCost(bad)
    with pytest.raises(ConfigError, match="does not exist"):
        make_cost_model(str(tmp_path / "missing.json"))
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(RecordError, match="not valid JSON"):
        make_cost_model(str(tmp_path / "bad.json"))
    with pytest.raises(UnknownNameError, match="unknown cost model 'fancy'"):
        make_cost_model("fancy")


@pytest.mark.parametrize(
    "extra, message",
    [
        ({"size_class": {"edges": [8], "add": [0.0, -0.5]}}, "size_class.add[1] -0.5 must be >= 0"),
        ({"size_class": {"edges": ["8"], "add": [0.0, 1.0]}}, "size_class.edges[0] '8' must be"),
        ({"size_class": {"edges": [27, 8], "add": [0, 0, 0]}}, "must increase strictly"),
        ({"distance": {"origin": [0, 0], "per_cell": -1.0}}, "distance.per_cell -1.0 must be >= 0"),
        ({"distance": {"origin": ["a", 0], "per_cell": 1.0}}, "distance.origin[0] 'a'"),
        ({"scale": "abc"}, "scale 'abc' must be a finite number"),
        ({"scale": 0}, "scale 0 must be > 0"),
    ],
)
def test_table_fields_are_range_checked(extra, message):
    with pytest.raises(RecordError, match=re.escape(message)):
        TableCost(_table(**extra))


@pytest.mark.parametrize(
    "field, value, message",
    [
        ("mean", -1.0, "faces.top.0.mean -1.0 must be >= 0"),
        ("mean", "3.1", "faces.top.0.mean '3.1' must be a finite number"),
        ("std", -0.1, "faces.top.0.std -0.1 must be >= 0"),
        ("fail_rate", 1.5, "faces.top.0.fail_rate 1.5 must be in [0, 1]"),
        ("n", -3, "faces.top.0.n -3 must be >= 0"),
    ],
)
def test_table_cells_are_range_checked(field, value, message):
    bad = _table()
    bad["faces"]["top"]["0"][field] = value
    with pytest.raises(RecordError, match=re.escape(message)):
        TableCost(bad)


def test_unreadable_tables_are_one_line_errors(tmp_path):
    latin = tmp_path / "latin1.json"
    latin.write_bytes(json.dumps(_table()).encode()[:-1] + b', "note": "caf\xe9"}')
    with pytest.raises(RecordError, match="not UTF-8"):
        make_cost_model(str(latin))
    folder = tmp_path / "costs.json"
    folder.mkdir()
    with pytest.raises(RecordError, match="is a folder"):
        make_cost_model(str(folder))


def test_a_negative_table_cannot_make_a_negative_episode_time(tmp_path):
    """The probe that found the bug: negative size_class.add gave total_time -3512."""
    from step_sim.cli import main

    path = tmp_path / "neg.json"
    path.write_text(json.dumps(_table(size_class={"edges": [1], "add": [0.0, -100.0]})))
    assert main(["evaluate", "--episodes", "1", "--buffer", "1", "--cost-model", str(path)]) == 2


@pytest.mark.parametrize(
    "where, message",
    [
        ("mean", "faces.top.0.mean 1e+308 must be >= 0 and <= 3600"),
        ("mass", "faces.top.0.mass.light.mean 1e+308 must be >= 0 and <= 3600"),
        ("slot", "slot.add.top[0] 1e+308 must be >= -3600 and <= 3600"),
    ],
)
def test_a_mean_of_1e308_is_refused_when_the_table_loads(tmp_path, where, message):
    """Issue 31 row 16: such a table overflowed the first episode's total to infinity and
    failed only when the record was written."""
    from step_sim.cli import main

    table = json.loads(open("assets/costs/measured_slot.json").read())
    cell = table["faces"]["top"]["0"]
    if where == "mean":
        cell["mean"] = 1e308
    elif where == "mass":
        cell["mass"]["light"]["mean"] = 1e308
    else:
        table["slot"]["add"]["top"][0] = 1e308
    with pytest.raises(RecordError, match=re.escape(message)):
        TableCost(table)
    path = tmp_path / "huge.json"
    path.write_text(json.dumps(table))
    out = tmp_path / "recs"
    argv = ["evaluate", "--episodes", "1", "--buffer", "1", "--cost-model", str(path)]
    assert main([*argv, "--records", str(out)]) == 2
    assert not out.exists() or not list(out.iterdir())


def test_a_cost_model_is_named_once_by_a_typed_spec(tmp_path):
    from step_sim.packing.costs import ASSIGNED_COSTS, CostModelSpec

    assert CostModelSpec.parse("assigned") == ASSIGNED_COSTS and ASSIGNED_COSTS.assigned
    table = CostModelSpec.parse("table:x/t.json")
    assert table == CostModelSpec.parse("x/t.json") == CostModelSpec("x/t.json")
    assert table.text() == "x/t.json" and CostModelSpec.parse(table) is table
    assert isinstance(make_cost_model(ASSIGNED_COSTS), AssignedCost)
    with pytest.raises(UnknownNameError, match="table:<path>"):
        CostModelSpec.parse("table:")
    with pytest.raises(UnknownNameError, match="<path>.json"):
        make_cost_model("measured")

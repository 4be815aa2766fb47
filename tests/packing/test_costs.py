import json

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

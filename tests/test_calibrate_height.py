"""The target-height term fitted on episode actions (step_sim/calibrate/height.py): the fit
recovers a known line, its intervals and held-out scores, the CLI and its guards."""

import json
from pathlib import Path

import numpy as np
import pytest

from step_sim.calibrate.height import fit_height, height_report, height_rows
from step_sim.cli import main
from step_sim.errors import RecordError
from step_sim.packing import FACES, TableCost
from step_sim.packing.items import Item

ROOT = Path(__file__).resolve().parents[1]
SLOT_TABLE = ROOT / "assets" / "costs" / "measured_slot.json"
STORE_ROW = ROOT / "experiments" / "results" / "physics_runs_r21" / "top-face-space"


def _records(offset: float, per_cell: float, episodes: int = 30, seed: int = 0) -> list[dict]:
    """Episodes of top-face actions whose measured seconds are the table's plan plus
    ``offset + per_cell * z`` plus noise (a skewed tail, as physics has)."""
    table = TableCost(json.loads(SLOT_TABLE.read_text()))
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(episodes):
        items, placements, actions = [], [], []
        for i in range(12):
            surf = dict.fromkeys(FACES, int(rng.integers(3)))
            items.append({"id": i, "dims": [2, 2, 2], "surfaces": surf})
            z, slot = int(rng.integers(10)), int(rng.integers(3))
            placements.append({"item": i, "face": "top", "rotated": False,
                               "position": [0, 0, z], "size": [2, 2, 2]})  # fmt: skip
            plan = table.time_cost(Item(i, (2, 2, 2), surf), "top", False, None, slot)
            noise = rng.normal(0, 1.0) + (rng.exponential(3.0) - 3.0)
            actions.append({"item": i, "face": "top", "outcome": "placed", "slot": slot,
                            "cell": [0, 0, z],
                            "total_s": plan + offset + per_cell * z + noise})  # fmt: skip
        actions.append({**actions[0], "item": 99, "outcome": "refused"})  # not counted
        out.append({"items": items, "placements": placements, "sim": {"actions": actions}})
    return out


def test_the_fit_recovers_the_line_with_intervals_and_held_out_scores():
    table = json.loads(SLOT_TABLE.read_text())
    block = fit_height(_records(1.5, -0.3), table, seed=0)
    assert block["n"] == 30 * 12 and block["episodes"] == 30
    lo, hi = block["ci95"]["per_cell"]
    assert lo < -0.3 < hi and hi - lo < 0.3
    lo, hi = block["ci95"]["offset"]
    assert lo < 1.5 < hi
    ho = block["heldout"]
    assert ho["with"]["rmse_s"] < ho["without"]["rmse_s"]
    assert [r["z"] for r in block["by_height"]] == list(range(10))
    assert fit_height(_records(1.5, -0.3), table, seed=0) == block  # seeded
    report = height_report({**block, "source": {"stores": ["s"], "commit": "x"}})
    assert f"per cell {block['per_cell']:+.3f} s" in report and report.count("\n|") == 12


def test_a_table_height_block_is_left_out_of_the_residual():
    table = json.loads(SLOT_TABLE.read_text())
    recs = _records(0.0, 0.0, episodes=3)
    with_block = {**table, "height": {"offset": 9.0, "per_cell": 1.0}}
    assert np.array_equal(height_rows(recs, table)[1], height_rows(recs, with_block)[1])


def test_records_without_physics_or_heights_are_refused():
    table = json.loads(SLOT_TABLE.read_text())
    with pytest.raises(RecordError, match="no physics actions"):
        height_rows([{"items": [], "placements": []}], table)
    flat = _records(0.0, 0.0, episodes=2)
    for rec in flat:
        for a in rec["sim"]["actions"]:
            a["cell"] = [0, 0, 3]
    with pytest.raises(RecordError, match="need two heights"):
        fit_height(flat, table)


def test_the_cli_writes_a_loadable_table_and_its_report(tmp_path, capsys):
    out = tmp_path / "h.json"
    args = ["calibrate", "--height-for", str(SLOT_TABLE), "--height-from", str(STORE_ROW)]
    assert main([*args, "--out", str(out)]) == 0
    table = json.loads(out.read_text())
    cost = TableCost(table)
    assert cost.height is not None and cost.slot is not None and table["height"]["n"] > 100
    assert (tmp_path / "h_height_report.md").exists()
    assert "height term from" in capsys.readouterr().out


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--height-for", str(SLOT_TABLE)], "go together"),
        (["--height-from", str(STORE_ROW)], "go together"),
        (["--height-for", str(SLOT_TABLE), "--height-from", "/nonexistent"], "is not a folder"),
    ],
)
def test_height_flags_are_checked_before_any_work(tmp_path, capsys, extra, message):
    out = tmp_path / "h.json"
    assert main(["calibrate", *extra, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not out.exists()


def test_height_from_validates_its_records_first(tmp_path, capsys):
    """Issue 31 row 5: records whose actions carry total_s = -1e6 fit no term."""
    import shutil

    store = tmp_path / "store"
    store.mkdir()
    for p in sorted(STORE_ROW.glob("e*.json"))[:2]:
        shutil.copy(p, store / p.name)
    first = sorted(store.glob("e*.json"))[0]
    data = json.loads(first.read_text())
    for rec in data.get("episodes", [data]):
        for a in rec["sim"]["actions"]:
            a["total_s"] = -1e6
    first.write_text(json.dumps(data))
    out = tmp_path / "h.json"
    args = ["calibrate", "--height-for", str(SLOT_TABLE), "--height-from", str(store)]
    assert main([*args, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"--height-from '{first}' episode 0" in err and "total_s -1000000" in err
    assert not out.exists()


def test_a_height_term_beyond_an_hour_is_refused_at_load():
    table = json.loads(SLOT_TABLE.read_text())
    with pytest.raises(RecordError, match="height.per_cell -1000000.0 must be >= -3600"):
        TableCost({**table, "height": {"offset": 0.0, "per_cell": -1e6}})

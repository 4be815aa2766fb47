"""The conveyor-slot trials (step_sim/calibrate/slots.py): plan, block, one run, CLI guards."""

import json
from pathlib import Path

import pytest

from step_sim.calibrate.slots import (
    N_SLOTS,
    run_slot_trial,
    slot_block,
    slot_plan,
    slot_report,
    write_slot_outputs,
)
from step_sim.cli import main
from step_sim.errors import ConfigError
from step_sim.packing import FACES, TableCost

SHIPPED = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"


def test_slot_plan_is_seeded_and_runs_each_box_alone_and_from_every_slot():
    a, b = slot_plan(3, 0), slot_plan(3, 0)
    assert a == b and a != slot_plan(3, 1)
    assert len(a) == len(FACES) * 3 * (1 + N_SLOTS)
    for face in FACES:
        mine = [t for t in a if t["face"] == face]
        for box in range(3):
            runs = [t for t in mine if t["box"] == box]
            assert [t["slot"] for t in runs] == [None, 0, 1, 2]
            assert len({(tuple(t["dims"]), tuple(t["position"])) for t in runs}) == 1
    assert {(t["category"], t["level"]) for t in a} == {(0, 0)}
    with pytest.raises(ConfigError, match="must be an integer >= 1"):
        slot_plan(0, 0)
    with pytest.raises(ConfigError, match="exceeds"):
        slot_plan(10_000, 0)


def _run(face, box, slot, total, outcome="placed"):
    return {"face": face, "box": box, "slot": slot, "total_s": total, "outcome": outcome}


def test_the_block_is_the_mean_paired_difference_of_boxes_placed_in_both_runs():
    runs = []
    for face in FACES:
        runs += [_run(face, 0, None, 10.0), _run(face, 0, 0, 12.0), _run(face, 0, 1, 9.0)]
        runs += [_run(face, 0, 2, 11.0), _run(face, 1, None, 20.0), _run(face, 1, 0, 26.0)]
        runs += [_run(face, 1, 1, 21.0, "dropped"), _run(face, 1, 2, 19.0)]
    block = slot_block(runs, seed=0, wall_s=1.0)
    for face in FACES:
        assert block["add"][face] == [4.0, -1.0, 0.0]  # slot 1 of box 1 was not placed
        assert block["n"][face] == [2, 1, 2]
    t = json.loads(SHIPPED.read_text())
    t["slot"] = block
    assert TableCost(t).slot.offset("left", 0) == 4.0  # the table reads what it writes
    assert "| left | +4.00 [+2.00, +6.00] (2) | -1.00 [-1.00, -1.00] (1) |" in slot_report(block)


def test_the_outputs_are_the_table_the_runs_and_the_report(tmp_path):
    runs = [_run(f, 0, s, 5.0) | {"dims": (1, 2, 3)} for f in FACES for s in (None, 0, 1, 2)]
    t = json.loads(SHIPPED.read_text()) | {"slot": slot_block(runs, seed=0, wall_s=1.0)}
    table, trials, report = write_slot_outputs(t, runs, tmp_path / "m.json")
    assert TableCost.from_json(table).slot.offset("top", 2) == 0.0
    assert len(json.loads(trials.read_text())) == len(runs)
    assert report.name == "m_slot_report.md" and "| top |" in report.read_text()


def test_one_slot_run_executes_from_its_slot_in_physics():
    trial = next(t for t in slot_plan(1, 0) if t["face"] == "top" and t["slot"] == 2)
    r = run_slot_trial(trial)
    assert r["outcome"] == "placed" and r["slot"] == 2 and r["total_s"] > 0


def test_a_whole_bin_slot_run_executes_in_the_cell_laid_out_for_that_bin():
    from step_sim.calibrate import slots

    plan = slot_plan(1, 0, "whole")
    assert all(t["bin"] == "whole" for t in plan) and all("bin" not in t for t in slot_plan(1, 0))
    trial = next(t for t in plan if t["face"] == "top" and t["slot"] == 0)
    r = run_slot_trial(trial)
    assert r["outcome"] == "placed" and r["bin"] == "whole"
    key = (*trial["dims"], "whole")
    assert slots._ENVS[key].task.layout.grid == (11, 14, 10)


def test_slot_flags_are_checked_before_any_trial(tmp_path, capsys):
    out = tmp_path / "t.json"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "step-sim.costs/1"}))
    for args, message in [
        (["--slots-for", str(SHIPPED), "--slot-boxes", "0"], "--slot-boxes must be >= 1"),
        (["--slot-boxes", "-2"], "--slot-boxes must be"),
        (["--quick", "--slot-boxes", "2"], "--quick runs no slot trials"),
        (["--slots-for", str(bad), "--slot-boxes", "1"], "cost table 'faces'"),
        (["--slots-for", str(tmp_path / "none.json"), "--slot-boxes", "1"], "does not exist"),
    ]:
        assert main(["calibrate", *args, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert message in err and err.count("\n") == 1
    assert not out.exists()

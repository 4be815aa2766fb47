"""`step-sim calibrate`: bad input fails in one line before any trial; `--quick` runs the
whole pipeline (plan, physics, table, trials, report) in well under a minute."""

from __future__ import annotations

import json
import os

import pytest

import step_sim.calibrate
from step_sim.cli import main
from step_sim.errors import RecordError
from step_sim.packing import TableCost


@pytest.fixture
def no_physics(monkeypatch):
    """Fail the test if a calibration starts."""

    def refuse(*_a, **_k):
        raise AssertionError("the calibration started despite bad input")

    monkeypatch.setattr(step_sim.calibrate, "calibrate", refuse)


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--trials", "0"], "--trials must be an integer >= 1, got 0"),
        (["--levels", "9"], "speed level"),
        (["--levels", "0,x"], "--levels '0,x' must be integers"),
        (["--low-trials", "-1"], "--low-trials must be an integer >= 0"),
        (["--workers", "0"], "--workers must be >= 1"),
        (["--bin", "cube"], "unknown bin 'cube'"),
        (["--bin", "whole", "--drops-for", "t.json"], "drop --bin"),
    ],
)
def test_bad_input_fails_in_one_line_before_work(extra, message, tmp_path, capsys, no_physics):
    assert main(["calibrate", "--out", str(tmp_path / "c.json"), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_an_unwritable_out_fails_before_work(tmp_path, capsys, no_physics):
    blocker = tmp_path / "file"
    blocker.write_text("")
    target = "/sys/step-sim-probe/c.json" if os.geteuid() == 0 else str(blocker / "c.json")
    assert main(["calibrate", "--quick", "--out", target]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and len(err.strip().splitlines()) == 1


def test_quick_calibration_writes_a_partial_table_trials_and_report(tmp_path, capsys):
    out = tmp_path / "quick" / "q.json"
    assert main(["calibrate", "--quick", "--workers", "1", "--seed", "0", "--out", str(out)]) == 0
    assert "3 trials in" in capsys.readouterr().out
    table = json.loads(out.read_text())
    trials = json.loads((tmp_path / "quick" / "q_trials.json").read_text())
    report = (tmp_path / "quick" / "q_report.md").read_text()
    assert table["source"]["quick"] is True and table["source"]["n_trials"] == 3
    assert set(table["faces"]) == {"top"} and set(table["faces"]["top"]) == {"0", "1", "2"}
    for cat, cell in table["faces"]["top"].items():
        mine = [t for t in trials if str(t["category"]) == cat]
        assert cell["n"] == 1 and cell["placed"] == int(mine[0]["placed"])
        lo, hi = cell["fail_rate_ci"]
        assert lo <= cell["fail_rate"] <= hi and cell["mean_ci"][0] <= cell["mean"]
        assert set(cell["mass"]) == {"light"} and cell["mass"]["light"]["n"] == 1
    assert table["mass_classes"]["edges_kg"] == [1.14, 3.0]
    assert all(t["total_s"] > 0 for t in trials)
    assert "Dex-Net 3.0" in report and "| top | smooth | 0 | 1 |" in report
    with pytest.raises(RecordError, match="'faces' must have exactly"):
        TableCost(table)  # a smoke run is not a cost table


@pytest.fixture
def fake_trials(monkeypatch):
    """Trials without physics (in process: --workers 1), the commit fixed."""
    import step_sim.calibrate.run as run

    def trial(t):
        total = 2.0 + sum(t["dims"]) / 10.0 + t["category"]
        return {**t, "total_s": total, "transport_s": total / 2, "reorient_s": 0.0,
                "retry_s": 0.0, "retries": 0, "placed": True, "outcome": "placed",
                "status": "placed", "level_used": t["level"], "safety_factor": 2.0,
                "failures": [], "wall_s": 0.01}  # fmt: skip

    monkeypatch.setattr(run, "run_trial", trial)
    monkeypatch.setattr(run, "checkout_commit", lambda: "abc1234")


def test_out_folders_are_created(tmp_path, capsys, fake_trials):
    """Issue 31 row 9: `--out calA/t.json` where calA/ does not exist yet."""
    out = tmp_path / "calA" / "t.json"
    argv = ["calibrate", "--trials", "1", "--low-trials", "0", "--workers", "1"]
    assert main([*argv, "--out", str(out)]) == 0
    assert out.is_file() and (tmp_path / "calA" / "t_trials.json").is_file()
    assert not (tmp_path / "calA" / "t_partial.jsonl").exists()  # the table holds them now


def test_quick_never_writes_the_shipped_table_by_default(tmp_path, monkeypatch, fake_trials):
    """Issue 31 row 10: `calibrate --quick` from the project root, default --out."""
    shipped = tmp_path / "assets" / "costs" / "measured.json"
    shipped.parent.mkdir(parents=True)
    shipped.write_text(open("assets/costs/measured.json").read())
    before = shipped.read_bytes()
    monkeypatch.chdir(tmp_path)
    assert main(["calibrate", "--quick", "--workers", "1"]) == 0
    assert shipped.read_bytes() == before
    assert json.loads((tmp_path / "out/calibrate/quick.json").read_text())["source"]["quick"]


def test_quick_refuses_to_replace_a_complete_table(tmp_path, capsys, fake_trials):
    out = tmp_path / "measured.json"
    out.write_text(open("assets/costs/measured.json").read())
    assert main(["calibrate", "--quick", "--workers", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "holds a complete cost table" in err and len(err.strip().splitlines()) == 1
    assert TableCost(json.loads(out.read_text()))  # untouched
    assert main(["calibrate", "--quick", "--workers", "1", "--out", str(out), "--overwrite"]) == 0


def test_quick_on_an_interrupted_full_run_is_refused_and_keeps_its_trials(
    tmp_path, capsys, fake_trials
):
    """Issue 31 row 1, through the command: the checkpoint and its trials stay."""
    out = tmp_path / "t.json"
    partial = tmp_path / "t_partial.jsonl"
    partial.write_text('{"schema": "step-sim.calibration-checkpoint/1", "commit": "abc1234", '
                       '"plan": "0123456789abcdef"}\n')  # fmt: skip
    before = partial.read_bytes()
    for extra in ([], ["--resume"]):
        assert main(["calibrate", "--quick", "--workers", "1", "--out", str(out), *extra]) == 2
        err = capsys.readouterr().err
        assert "another plan" in err and len(err.strip().splitlines()) == 1
        assert partial.read_bytes() == before and not out.exists()


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--drop-carries", "0"], "drop carries 0 must be an integer >= 1"),
        (["--quick"], "--drops-for runs the drop trials alone"),
        (["--slot-boxes", "2"], "--drops-for runs the drop trials alone"),
    ],
)
def test_bad_drop_runs_fail_in_one_line_before_work(extra, message, tmp_path, capsys, monkeypatch):
    import step_sim.calibrate.drops

    def refuse(*_a, **_k):
        raise AssertionError("the drop trials started despite bad input")

    monkeypatch.setattr(step_sim.calibrate.drops, "calibrate_drops", refuse)
    table = os.path.join(
        os.path.dirname(step_sim.__file__), "..", "assets", "costs", "measured.json"
    )
    argv = ["calibrate", "--drops-for", table, "--out", str(tmp_path / "d.json"), *extra]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_a_drop_run_never_writes_over_the_table_it_reads(tmp_path, capsys):
    table = tmp_path / "t.json"
    table.write_text("{}")
    assert main(["calibrate", "--drops-for", str(table), "--out", str(table)]) == 2
    assert "is the table --drops-for reads" in capsys.readouterr().err
    assert table.read_text() == "{}"


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--seal-scale", "0"], "seal scale 0.0 outside (0, 2.222]"),
        (["--seal-scale", "2.5"], "seal scale 2.5 outside (0, 2.222]"),
        (["--seal-scale", "nan"], "seal scale nan outside (0, 2.222]"),
        (["--seal-scale", "0.7", "--from-trials", "t.json"], "--from-trials runs none"),
        (["--seal-scale", "0.7", "--slots-for", "t.json", "--slot-boxes", "1"],
         "--slots-for runs none"),
    ],
)  # fmt: skip
def test_a_bad_seal_scale_fails_in_one_line_before_work(extra, message, tmp_path, capsys,
                                                        no_physics):  # fmt: skip
    assert main(["calibrate", "--out", str(tmp_path / "c.json"), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert not list(tmp_path.iterdir())


def test_a_calibration_at_a_seal_scale_runs_its_trials_with_it_and_says_so(
    tmp_path, capsys, fake_trials
):
    out = tmp_path / "s.json"
    argv = ["calibrate", "--trials", "1", "--low-trials", "0", "--workers", "1"]
    assert main([*argv, "--seal-scale", "0.7", "--out", str(out)]) == 0
    table = json.loads(out.read_text())
    trials = json.loads((tmp_path / "s_trials.json").read_text())
    assert table["source"]["seal_scale"] == 0.7 and {t["seal_scale"] for t in trials} == {0.7}
    assert '"seal_scale": 0.7' in (tmp_path / "s_report.md").read_text()
    shipped = tmp_path / "m.json"
    assert main([*argv, "--out", str(shipped)]) == 0
    assert "seal_scale" not in json.loads(shipped.read_text())["source"]


def test_drops_at_a_seal_scale_pass_it_on_and_refuse_start_levels(tmp_path, capsys, monkeypatch):
    import step_sim.calibrate.drops

    calls = []

    def fake(carries, seed, workers, ray, start_carries=0, seal_scale=1.0):
        calls.append(seal_scale)
        return {"source": {"wall_s": 0.0}, "cells": {}}, []

    monkeypatch.setattr(step_sim.calibrate.drops, "calibrate_drops", fake)
    monkeypatch.setattr(step_sim.calibrate.drops, "write_drop_outputs", lambda t, r, o: (o,))
    table = os.path.join(
        os.path.dirname(step_sim.__file__), "..", "assets", "costs", "measured.json"
    )
    argv = ["calibrate", "--drops-for", table, "--out", str(tmp_path / "d.json")]
    assert main([*argv, "--seal-scale", "1.3"]) == 0 and calls == [1.3]
    assert main([*argv, "--seal-scale", "1.3", "--start-carries", "189"]) == 2
    err = capsys.readouterr().err
    assert "certified at the shipped seal" in err and len(err.strip().splitlines()) == 1
    assert calls == [1.3]

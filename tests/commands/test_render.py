"""`step-sim render`: every number range-checked, NaN refused, before the cell is built
(issue 31, rows 14 and 15)."""

from __future__ import annotations

import pytest

import step_sim.sim
from step_sim.cli import main


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--width", "0"], "--width 0 must be >= 16"),
        (["--height", "99999"], "--height 99999 must be >= 16 and <= 4096"),
        (["--fps", "nan"], "--fps nan must be a finite number"),
        (["--fps", "1e-9"], "--fps 1e-09 must be >= 1"),
        (["--seconds", "nan"], "--seconds nan must be a finite number"),
        (["--seconds", "inf"], "--seconds inf must be a finite number"),
        (["--seconds", "0"], "--seconds 0.0 must be > 0"),
        (["--boxes", "0"], "--boxes 0 must be >= 1"),
    ],
)
def test_bad_numbers_fail_in_one_line_before_the_cell(
    tmp_path, capsys, monkeypatch, extra, message
):
    def refuse(*_a, **_k):
        raise AssertionError("the cell was built despite bad input")

    monkeypatch.setattr(step_sim.sim, "load", refuse)
    out = tmp_path / "v.mp4"
    assert main(["render", "--out", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not list(tmp_path.iterdir())

"""`step-sim pareto`: a STEP checkpoint's preference sweep, under either end rule."""

from __future__ import annotations

import json

from step_sim.cli import main


def _sweep(out, *extra):
    argv = ["pareto", "--checkpoint", "assets/checkpoints/step_moppo_k1.pt", "--buffer", "1",
            "--episodes", "2", "--points", "2", "--out", str(out), *extra]  # fmt: skip
    assert main(argv) == 0
    return json.loads((out / "hypervolume.json").read_text())


def test_the_end_rule_reaches_the_sweep_and_its_files(tmp_path):
    none = _sweep(tmp_path / "none")
    head = _sweep(tmp_path / "head", "--end-rule", "head-fits-nowhere")
    assert "end_rule" not in none and head["end_rule"] == "head-fits-nowhere"


def test_an_unknown_end_rule_is_refused_in_one_line_before_any_episode(tmp_path, capsys):
    argv = ["pareto", "--episodes", "1", "--points", "2", "--end-rule", "never",
            "--out", str(tmp_path / "x")]  # fmt: skip
    assert main(argv) != 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown end rule 'never'" in err[0] and "head-fits-nowhere" in err[0]
    assert not (tmp_path / "x" / "hypervolume.json").exists()

"""`step-sim reach-map`: bad input is refused in one line before the cell is built."""

from __future__ import annotations

from step_sim.cli import main


def test_unknown_task_lists_the_registered_ones(capsys, tmp_path):
    assert main(["reach-map", "--task", "pack_buffer9", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "pack_buffer9" in err and "pack_buffer3" in err and "Traceback" not in err


def test_an_output_path_that_is_a_file_is_refused(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["reach-map", "--out", str(blocker)]) == 2
    assert "--out" in capsys.readouterr().err

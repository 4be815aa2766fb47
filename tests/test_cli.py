"""CLI tests for the packing commands: episode, evaluate, validate."""

import json

import pytest

from step_sim.cli import main


def test_episode_writes_record_and_png(tmp_path, capsys):
    assert (
        main(
            [
                "episode",
                "--policy",
                "reorient-time",
                "--buffer",
                "2",
                "--seed",
                "3",
                "--out",
                str(tmp_path),
            ]
        )
        == 0
    )
    (rec_path,) = tmp_path.glob("reorient-time-k2-s3-*.json")  # -<hash of the inputs>
    png = rec_path.with_suffix(".png")
    assert rec_path.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rec = json.loads(rec_path.read_text())
    assert rec["schema"] == "step-sim.episode/1" and rec["buffer_size"] == 2
    assert main(["validate", str(rec_path)]) == 0
    assert "1 record(s) valid" in capsys.readouterr().out
    # same seed, same record
    assert (
        main(
            [
                "episode",
                "--policy",
                "reorient-time",
                "--buffer",
                "2",
                "--seed",
                "3",
                "--out",
                str(tmp_path / "again"),
            ]
        )
        == 0
    )
    assert json.loads((tmp_path / "again" / rec_path.name).read_text()) == rec


def test_evaluate_prints_row_and_writes_records(tmp_path, capsys):
    args = [
        "evaluate",
        "--policy",
        "top-face-space",
        "--buffer",
        "1",
        "--episodes",
        "3",
        "--seed",
        "0",
        "--records",
        str(tmp_path),
        "--json",
        str(tmp_path / "s.json"),
    ]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "| Method | Uti |" in out and "| top-face-space-1 |" in out
    summary = json.loads((tmp_path / "s.json").read_text())
    assert summary["episodes"] == 3 and summary["top_pct"] == 100.0
    (recs,) = tmp_path.glob("top-face-space-k1-s0-*.json")
    assert main(["validate", str(recs)]) == 0
    eps = json.loads(recs.read_text())["episodes"]
    assert summary["util_mean"] == pytest.approx(100 * sum(e["utilization"] for e in eps) / 3)


def test_evaluate_mcts_with_simulations(tmp_path, capsys):
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "mcts",
                "--buffer",
                "2",
                "--episodes",
                "1",
                "--simulations",
                "3",
                "--preference",
                "1,0",
                "--json",
                str(tmp_path / "m.json"),
            ]
        )
        == 0
    )
    s = json.loads((tmp_path / "m.json").read_text())
    assert s["simulations"] == 3 and s["preference"] == [1.0, 0.0]


def test_errors_are_clean(tmp_path, capsys):
    assert main(["evaluate", "--policy", "nope", "--episodes", "1"]) == 2
    assert "unknown policy 'nope'" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"schema": "step-sim.episode/1"}))
    assert main(["validate", str(bad)]) == 2
    assert "missing key" in capsys.readouterr().err
    assert main(["episode", "--video", "x.mp4", "--out", str(tmp_path)]) == 2
    assert "--sim" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["evaluate", "--preference", "1,2,3"])


def test_evaluate_with_a_cost_table(tmp_path, capsys):
    faces = ("top", "front", "back", "left", "right")
    table = {
        "schema": "step-sim.costs/1",
        "units": "s",
        "faces": {
            f: {str(c): {"mean": 3.0 + i + c} for c in range(3)} for i, f in enumerate(faces)
        },
    }
    path = tmp_path / "costs.json"
    path.write_text(json.dumps(table))
    out = tmp_path / "s.json"
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "reorient-time",
                "--buffer",
                "2",
                "--episodes",
                "2",
                "--cost-model",
                str(path),
                "--json",
                str(out),
            ]
        )
        == 0
    )
    s = json.loads(out.read_text())
    assert s["cost_model"]["name"] == "table" and s["cost_model"]["scale"] == 9.0
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "random",
                "--episodes",
                "1",
                "--cost-model",
                str(tmp_path / "missing.json"),
            ]
        )
        == 2
    )
    assert "does not exist" in capsys.readouterr().err


def test_physics_only_flags_without_sim_are_a_clean_error(tmp_path, capsys):
    assert main(["episode", "--max-items", "3", "--out", str(tmp_path)]) == 2
    assert "--max-items" in capsys.readouterr().err


def test_unknown_placement_lists_the_choices(capsys):
    assert main(["evaluate", "--policy", "random", "--episodes", "1", "--placement", "magic"]) == 2
    err = capsys.readouterr().err
    for name in ("heuristic", "contact", "learned", "learned-contactkey"):
        assert name in err


def test_evaluate_with_learned_placement_and_gopt_var1(tmp_path):
    out = tmp_path / "row.json"
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "top-face-space",
                "--buffer",
                "1",
                "--episodes",
                "1",
                "--placement",
                "learned",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    assert json.loads(out.read_text())["episodes"] == 1
    assert (
        main(
            [
                "evaluate",
                "--policy",
                "gopt-var1",
                "--buffer",
                "1",
                "--episodes",
                "1",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    assert json.loads(out.read_text())["episodes"] == 1

"""`step-sim validate` / `export` / `--cost-model` on hostile JSON: one line, no traceback,
unknown schemas refused by name (issue 31, rows 6, 12 and 13)."""

from __future__ import annotations

import json

import pytest

from step_sim.cli import main
from step_sim.errors import RecordError
from step_sim.files import MAX_DEPTH, parse_json, read_json

EVAL = ["evaluate", "--policy", "top-face-space", "--buffer", "1", "--episodes", "1"]


@pytest.fixture
def record_file(tmp_path):
    out = tmp_path / "recs"
    assert main([*EVAL, "--records", str(out)]) == 0
    return next(out.glob("*.json"))


def test_an_unknown_record_schema_in_a_folder_is_refused_by_name(record_file, capsys):
    data = json.loads(record_file.read_text())
    data["episodes"][0]["schema"] = "step-sim.episode/2"
    (record_file.parent / "v2.json").write_text(json.dumps(data["episodes"][0]))
    capsys.readouterr()
    assert main(["validate", str(record_file.parent)]) == 2
    out, err = capsys.readouterr()
    assert "skipped" not in out
    assert "unknown schema 'step-sim.episode/2'" in err and "Traceback" not in err
    assert "total: 1 valid, 0 invalid record(s), 1 unreadable file(s)" in out


def _nested(depth: int) -> str:
    return '{"schema": "step-sim.costs/1", "faces": ' + "[" * depth + "]" * depth + "}"


@pytest.mark.parametrize("depth", [MAX_DEPTH + 1, 900, 100_000])
def test_deep_json_is_one_line_for_validate_export_and_cost_models(tmp_path, capsys, depth):
    deep = tmp_path / "deep.json"
    deep.write_text(_nested(depth))
    runs = [
        ["validate", str(deep)],
        ["export", str(deep), "--out", str(tmp_path / "b.glb")],
        [*EVAL, "--cost-model", str(deep)],
    ]
    for argv in runs:
        capsys.readouterr()
        assert main(argv) == 2, argv
        err = capsys.readouterr().err
        assert f"nests deeper than {MAX_DEPTH} levels" in err and "Traceback" not in err, argv
    assert not (tmp_path / "b.glb").exists()


def test_the_json_reader_counts_depth_and_keeps_shallow_files(tmp_path):
    assert parse_json('[[1], {"a": [2]}]', "x") == [[1], {"a": [2]}]
    parse_json("[" * MAX_DEPTH + "]" * MAX_DEPTH, "x")  # the limit itself is allowed
    with pytest.raises(RecordError, match="x nests deeper than"):
        parse_json("[" * (MAX_DEPTH + 1) + "]" * (MAX_DEPTH + 1), "x")
    (tmp_path / "t.json").write_text("[NaN]")
    with pytest.raises(RecordError, match="not valid JSON: NaN is not JSON"):
        read_json(tmp_path / "t.json", "table")


@pytest.mark.parametrize(
    "edit",
    [
        lambda r: r["items"][0].update(id=[0]),
        lambda r: r.update(obstacles=[{"item": {}, "after": 0, "block": [[0, 0, 0], [1, 1, 1]]}]),
        lambda r: r["items"][0]["surfaces"].update(top=1.0),
    ],
)
def test_mistyped_records_are_one_line_errors_for_validate_and_export(
    record_file, tmp_path, capsys, edit
):
    data = json.loads(record_file.read_text())
    edit(data["episodes"][0])
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    capsys.readouterr()
    assert main(["validate", str(bad)]) == 2
    assert "invalid episode record" in capsys.readouterr().err
    assert main(["export", str(bad), "--out", str(tmp_path / "b.glb")]) == 2
    err = capsys.readouterr().err
    assert "invalid episode record" in err and len(err.strip().splitlines()) == 1

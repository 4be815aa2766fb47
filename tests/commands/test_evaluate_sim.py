"""`step-sim evaluate --sim`: records that validate, a CSV and a summary; workers do not
change the records."""

import csv
import json

import pytest

from step_sim.bridge.closed_loop import WALL_CLOCK_KEYS
from step_sim.bridge.metrics import ACTION_COLUMNS
from step_sim.cli import main
from step_sim.packing import load_records

STEM = "top-face-space-pack_buffer3-s0-heuristic-tool-sim"


def _evaluate(out, episodes, workers, max_items=1):
    argv = ["evaluate", "--sim", "--task", "pack_buffer3", "--policy", "top-face-space"]
    argv += ["--episodes", str(episodes), "--seed", "0", "--workers", str(workers)]
    argv += ["--max-items", str(max_items), "--records", str(out)]
    argv += ["--json", str(out.parent / f"{out.name}-summary.json")]
    assert main(argv) == 0
    return load_records(out / f"{STEM}.json")


def _strip(recs):
    return [
        r | {"sim": {k: v for k, v in r["sim"].items() if k not in WALL_CLOCK_KEYS}} for r in recs
    ]


def test_one_episode_writes_valid_records_csv_and_summary(tmp_path, capsys):
    (rec,) = _evaluate(tmp_path / "recs", 1, 1)
    out = capsys.readouterr().out
    assert "on target %" in out and "top-face-space-pack_buffer3" in out
    assert main(["validate", str(tmp_path / "recs")]) == 0  # every JSON there is a record
    with open(tmp_path / "recs" / f"{STEM}-actions.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == ACTION_COLUMNS and len(rows) == len(rec["sim"]["actions"]) == 1
    assert rows[0]["outcome"] == rec["sim"]["actions"][0]["outcome"]
    summary = json.loads((tmp_path / "recs-summary.json").read_text())
    assert summary["episodes"] == 1 and summary["actions"] == 1
    assert set(summary["on_target_pct"]) == {"value", "lo", "hi", "n"}
    assert summary["stopped_episodes"] == 1  # max-items 1: the box limit is reported


def test_bad_arguments_fail_before_any_episode(tmp_path, capsys):
    base = ["evaluate", "--policy", "top-face-space", "--episodes", "1"]
    assert main([*base, "--sim", "--workers", "0"]) == 2
    assert "--workers 0" in capsys.readouterr().err
    assert main([*base, "--sim", "--task", "pack_buffer9"]) == 2
    assert "unknown task 'pack_buffer9'" in capsys.readouterr().err
    assert main([*base, "--workers", "2"]) == 2  # physics options without --sim
    assert "need --sim" in capsys.readouterr().err
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main([*base, "--sim", "--records", str(blocker / "d")]) == 2
    assert "--records" in capsys.readouterr().err


@pytest.mark.slow
def test_two_workers_give_the_records_of_one(tmp_path):
    one = _evaluate(tmp_path / "w1", 2, 1, max_items=2)
    two = _evaluate(tmp_path / "w2", 2, 2, max_items=2)
    assert [r["sim"]["episode"] for r in two] == [0, 1]
    assert _strip(two) == _strip(one)

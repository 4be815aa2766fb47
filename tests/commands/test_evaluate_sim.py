"""`step-sim evaluate --sim`: records that validate, a CSV and a summary; workers do not
change the records."""

import csv
import json

import pytest

from step_sim.bridge.metrics import ACTION_COLUMNS
from step_sim.bridge.physics_record import without_wall_clock
from step_sim.cli import main
from step_sim.packing import load_records

STEM = "top-face-space-pack_buffer3-s0-"
STORED = "experiments/results/physics_runs_r7/reorient-space/e000.json"
"""A stored closed-loop episode: what the faked physics below returns."""


def _evaluate(out, episodes, workers, max_items=1):
    argv = ["evaluate", "--sim", "--task", "pack_buffer3", "--policy", "top-face-space"]
    argv += ["--episodes", str(episodes), "--seed", "0", "--workers", str(workers)]
    argv += ["--max-items", str(max_items), "--records", str(out)]
    argv += ["--json", str(out.parent / f"{out.name}-summary.json")]
    assert main(argv) == 0
    (path,) = out.glob(f"{STEM}*-sim.json")
    return load_records(path)


@pytest.fixture
def fake_physics(monkeypatch):
    """``bridge.play.play_all`` without physics: each spec gets the stored episode (its
    index and seed set), reported to ``on_record`` as it finishes; ``.kill_after`` stops
    the run (KeyboardInterrupt) after that many episodes."""
    import copy

    import step_sim.bridge.play as play

    (stored,) = load_records(STORED)
    state = {"kill_after": None, "played": [], "workers": []}

    def play_all(specs, workers=1, on_record=None, ray=None):
        state["workers"].append(workers)
        out = []
        for i, spec in enumerate(specs):
            if state["kill_after"] is not None and len(state["played"]) >= state["kill_after"]:
                raise KeyboardInterrupt
            rec = copy.deepcopy(stored)
            rec["sim"]["episode"], rec["seed_root"] = spec.index, spec.seed
            state["played"].append(spec.index)
            out.append(rec)
            on_record(i, rec)
        return out

    monkeypatch.setattr(play, "play_all", play_all)
    return state


SIM = ["evaluate", "--sim", "--task", "pack_buffer3", "--policy", "top-face-space"]


def test_record_names_tell_max_items_apart(tmp_path, fake_physics):
    """Issue 31 row 8: `--max-items 1` into a folder holding the `--max-items 2` record."""
    out = tmp_path / "recs"
    for n in ("2", "1"):
        assert main([*SIM, "--episodes", "1", "--max-items", n, "--records", str(out)]) == 0
    assert len(list(out.glob("*-sim.json"))) == 2


def test_each_episode_is_written_as_it_finishes_and_a_resume_keeps_them(
    tmp_path, fake_physics, capsys
):
    """Issue 31 row 16: a kill after finished episodes keeps them; --resume plays the rest;
    the summary names the workers actually used (one: one episode left)."""
    out, summary = tmp_path / "recs", tmp_path / "s.json"
    argv = [*SIM, "--episodes", "3", "--records", str(out), "--json", str(summary)]
    fake_physics["kill_after"] = 2
    assert main([*argv, "--workers", "100000"]) == 130
    (partial,) = out.glob("*.partial")
    assert sorted(p.name for p in partial.iterdir()) == ["e0000.json", "e0001.json"]
    assert main(["validate", str(out)]) == 0  # every finished episode is a whole record
    assert main([*argv, "--workers", "100000"]) == 2  # not silently replayed
    assert "pass --resume" in capsys.readouterr().err
    fake_physics["kill_after"] = None
    fake_physics["played"].clear()
    assert main([*argv, "--workers", "100000", "--resume"]) == 0
    assert fake_physics["played"] == [2] and fake_physics["workers"][-1] == 1
    data = json.loads(summary.read_text())
    assert data["workers"] == 1 and data["resumed_episodes"] == 2 and data["episodes"] == 3
    (final,) = out.glob("*-sim.json")
    assert [r["sim"]["episode"] for r in load_records(final)] == [0, 1, 2]
    assert not partial.exists()


def _strip(recs):
    return [without_wall_clock(r) for r in recs]


def test_one_episode_writes_valid_records_csv_and_summary(tmp_path, capsys):
    (rec,) = _evaluate(tmp_path / "recs", 1, 1)
    out = capsys.readouterr().out
    assert "on target %" in out and "top-face-space-pack_buffer3" in out
    assert "placed / decision %" in out and "refused by cause" in out
    assert f"boxes: {len(rec['items'])} entered" in out
    assert main(["validate", str(tmp_path / "recs")]) == 0  # every JSON there is a record
    (actions,) = (tmp_path / "recs").glob(f"{STEM}*-sim-actions.csv")
    with open(actions, newline="") as f:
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

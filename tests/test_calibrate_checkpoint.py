"""A calibration that is interrupted resumes from its checkpoint (calibrate/checkpoint.py)."""

import json

import pytest

import step_sim.calibrate.run as run
from step_sim.calibrate.checkpoint import checkpoint_path, trial_key
from step_sim.errors import ConfigError


def _fake_trial(trial: dict) -> dict:
    """What ``run_trial`` returns, without physics: a placed action priced by its box."""
    total = 2.0 + sum(trial["dims"]) / 10.0 + trial["category"]
    return {**trial, "total_s": total, "transport_s": total / 2, "reorient_s": 0.0,
            "retry_s": 0.0, "retries": 0, "placed": True, "outcome": "placed",
            "status": "placed", "level_used": trial["level"], "safety_factor": 2.0,
            "failures": [], "wall_s": 0.01}  # fmt: skip


class _Killed(Exception):
    pass


@pytest.fixture
def cal(monkeypatch, tmp_path):
    """calibrate() on one box per face x mass class, in process, with fake trials."""
    calls = []
    monkeypatch.setattr(run, "checkout_commit", lambda: "abc1234")

    def calibrate(kill_after=None, resume=False, seed=0):
        def trial(t):
            if kill_after is not None and len(calls) >= kill_after:
                raise _Killed
            calls.append(t)
            return _fake_trial(t)

        monkeypatch.setattr(run, "run_trial", trial)
        ck = checkpoint_path(tmp_path / "measured.json")
        return run.calibrate(1, seed, 1, log=lambda *_: None, low_trials=0, checkpoint=ck,
                             resume=resume)  # fmt: skip

    calibrate.calls = calls
    calibrate.path = checkpoint_path(tmp_path / "measured.json")
    return calibrate


def test_an_interrupted_run_resumes_with_the_trials_it_lacks(cal):
    table0, whole, _ = cal()
    n = len(whole)
    cal.path.unlink()
    cal.calls.clear()
    with pytest.raises(_Killed):
        cal(kill_after=10)
    assert len(cal.path.read_text().splitlines()) == 1 + 10  # header + finished trials
    cal.calls.clear()
    table, resumed, _ = cal(resume=True)
    assert len(cal.calls) == n - 10  # only what the checkpoint lacked ran
    assert json.loads(json.dumps(resumed)) == json.loads(json.dumps(whole))
    assert table["faces"] == table0["faces"] and table["source"]["resumed_trials"] == 10


def test_a_torn_last_line_runs_that_trial_again(cal):
    with pytest.raises(_Killed):
        cal(kill_after=5)
    text = cal.path.read_text()
    cal.path.write_text(text[: len(text) - 20])  # killed while writing the 5th trial
    cal.calls.clear()
    _, results, _ = cal(resume=True)
    assert len(cal.calls) == len(results) - 4


def test_a_checkpoint_is_not_overwritten_nor_mixed_with_other_code_or_plans(cal, monkeypatch):
    with pytest.raises(_Killed):
        cal(kill_after=3)
    with pytest.raises(ConfigError, match="checkpoint exists .* pass --resume"):
        cal()
    with pytest.raises(ConfigError, match="another plan"):
        cal(resume=True, seed=1)
    monkeypatch.setattr(run, "checkout_commit", lambda: "fff0000")
    with pytest.raises(ConfigError, match="ran commit abc1234, this checkout is fff0000"):
        cal(resume=True)
    monkeypatch.setattr(run, "checkout_commit", lambda: "abc1234-dirty")
    with pytest.raises(ConfigError, match="uncommitted changes"):
        cal(resume=True)


def test_a_corrupt_checkpoint_is_refused(cal, monkeypatch):
    with pytest.raises(_Killed):
        cal(kill_after=3)
    lines = cal.path.read_text().splitlines()
    row = json.loads(lines[1])
    row["key"] = trial_key({"face": "top", "dims": [9, 9, 9]})
    cal.path.write_text("\n".join([lines[0], json.dumps(row), *lines[2:]]) + "\n")
    with pytest.raises(ConfigError, match="line 2: not a planned trial"):
        cal(resume=True)
    cal.path.write_text("not json\n" + "\n".join(lines) + "\n")
    with pytest.raises(ConfigError, match="line 1 is not JSON"):
        cal(resume=True)

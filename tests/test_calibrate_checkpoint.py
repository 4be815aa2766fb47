"""A calibration that is interrupted resumes from its checkpoint (calibrate/checkpoint.py)."""

import json

import pytest

import step_sim.calibrate.run as run
from step_sim.calibrate import checkpoint as ckpt
from step_sim.calibrate.checkpoint import checkpoint_path, plan_hash, trial_key
from step_sim.errors import ConfigError


def fake_trial(trial: dict) -> dict:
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

    def calibrate(kill_after=None, resume=False, seed=0, quick=False, overwrite=False, out=None):
        def trial(t):
            if kill_after is not None and len(calls) >= kill_after:
                raise _Killed
            calls.append(t)
            return fake_trial(t)

        monkeypatch.setattr(run, "run_trial", trial)
        ck = checkpoint_path(out or tmp_path / "measured.json")
        return run.calibrate(1, seed, 1, log=lambda *_: None, low_trials=0, checkpoint=ck,
                             resume=resume, quick=quick, overwrite=overwrite)  # fmt: skip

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


def test_a_quick_run_never_takes_over_a_full_runs_checkpoint(cal):
    """Issue 31 row 1: --quick (with or without --resume) on an interrupted full run's
    --out is refused; its finished trials stay; --overwrite discards them on purpose."""
    with pytest.raises(_Killed):
        cal(kill_after=7)
    before = cal.path.read_bytes()
    with pytest.raises(ConfigError, match="for another plan .*--resume, or --overwrite"):
        cal(quick=True)
    with pytest.raises(ConfigError, match=r"another plan \(--quick.*--overwrite to discard its 7"):
        cal(quick=True, resume=True)
    with pytest.raises(ConfigError, match="pick one"):
        cal(quick=True, resume=True, overwrite=True)
    assert cal.path.read_bytes() == before
    cal.calls.clear()
    _, results, _ = cal(quick=True, overwrite=True)
    assert len(results) == len(cal.calls) == 3
    assert json.loads(cal.path.read_text().splitlines()[0])["plan"] == plan_hash(run.quick_plan(0))


def test_a_torn_last_line_is_cut_before_the_resume_appends(cal):
    """Issue 31 row 2: kill, tear the last line, resume, kill again, resume: the second
    resume reads every line the first one wrote."""
    with pytest.raises(_Killed):
        cal(kill_after=5)
    text = cal.path.read_text()
    cal.path.write_text(text[: len(text) - 20])  # killed while writing the 5th trial
    cal.calls.clear()
    with pytest.raises(_Killed):
        cal(resume=True, kill_after=3)  # 3 more trials appended after the cut
    lines = cal.path.read_text().splitlines()
    assert len(lines) == 1 + 4 + 3 and all(json.loads(ln) for ln in lines)
    cal.calls.clear()
    table, results, _ = cal(resume=True)
    assert len(cal.calls) == len(results) - 7 and table["source"]["resumed_trials"] == 7


def test_a_last_line_without_its_newline_is_dropped_too(cal):
    with pytest.raises(_Killed):
        cal(kill_after=2)
    cal.path.write_bytes(cal.path.read_bytes()[:-1])  # killed before the newline
    assert len(ckpt.load(cal.path, "abc1234", _plan())) == 1
    ckpt.repair(cal.path)
    assert cal.path.read_bytes().endswith(b"\n") and len(cal.path.read_text().splitlines()) == 2


def _plan():
    plan = run.plan_trials(1, 0, (0,), 0)
    plan.sort(key=lambda t: (t["dims"], t["category"], t["face"], t["level"]))
    return plan


def test_the_checkpoint_folder_is_created(cal, tmp_path):
    """Issue 31 row 9: --out in a folder that does not exist yet."""
    out = tmp_path / "calA" / "deeper" / "t.json"
    table, results, _ = cal(out=out)
    assert checkpoint_path(out).exists() and len(results) == len(cal.calls)

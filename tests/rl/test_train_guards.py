"""The training command's guards: busy run folders, config ranges, and its workers'
lifetime (no orphan after ``kill -9`` or Ctrl-C of the trainer)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from step_sim.cli import main

TINY = ["train", "--config", "tiny", "--no-progress"]


def test_a_finished_run_is_not_overwritten_without_a_flag(tmp_path, capsys):
    out = tmp_path / "run"
    assert main([*TINY, "--out", str(out), "--updates", "2"]) == 0
    before = (out / "last.pt").read_bytes(), (out / "log.csv").read_text()
    assert main([*TINY, "--out", str(out), "--updates", "2"]) == 2
    assert "already holds a run" in capsys.readouterr().err
    assert ((out / "last.pt").read_bytes(), (out / "log.csv").read_text()) == before
    # --resume continues there; --overwrite moves the old run aside and starts over
    assert main([*TINY, "--out", str(out), "--resume", str(out), "--updates", "1"]) == 0
    assert main([*TINY, "--out", str(out), "--overwrite", "--updates", "2"]) == 0
    moved = tmp_path / "run.old-1"
    assert (moved / "last.pt").exists() and len((moved / "log.csv").read_text().splitlines()) == 4
    assert len((out / "log.csv").read_text().splitlines()) == 3  # header + 2 fresh rows


@pytest.mark.parametrize(
    "override, message",
    [
        ("lr=-1", "config field lr -1.0 must be > 0"),
        ("num_envs=0", "config field num_envs 0 must be >= 1"),
        ("batch_size=0", "config field batch_size 0 must be >= 1"),
        ("checkpoint_every=0", "config field checkpoint_every 0 must be >= 1"),
        ("gamma=1.5", "config field gamma 1.5 must be >= 0 and <= 1"),
        ("model.n_heads=3", "must be a multiple of model.n_heads 3"),
        ("placement=nope", "unknown config field placement 'nope'"),
        ("end_rule=sometimes", "unknown config field end_rule 'sometimes'"),
        ("cost_model=missing.json", "cost table 'missing.json' does not exist"),
    ],
)
def test_bad_config_values_fail_in_one_line_before_work(tmp_path, capsys, override, message):
    assert main([*TINY, "--out", str(tmp_path / "r"), "--set", override]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1
    assert not (tmp_path / "r").exists()


def _children(pid: int) -> list[int]:
    path = Path(f"/proc/{pid}/task/{pid}/children")
    return [int(c) for c in path.read_text().split()] if path.exists() else []


def _alive(pid: int) -> bool:
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except FileNotFoundError:
        return False
    return "\nState:\tZ" not in status  # a zombie has exited


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start_long_training(tmp_path) -> tuple[subprocess.Popen, list[int]]:
    cmd = [sys.executable, "-m", "step_sim.cli", *TINY, "--out", str(tmp_path / "r"),
           "--set", "workers=2", "--set", "ppo_updates=100000"]  # fmt: skip
    # the trainer starts as a terminal's foreground command does, with SIGINT at its
    # default: an ignored disposition is inherited through exec, and Python then never
    # raises KeyboardInterrupt (the pytest worker may have had SIGINT ignored by an
    # earlier test's library)
    proc = subprocess.Popen(
        cmd, stderr=subprocess.PIPE, start_new_session=True, preexec_fn=_default_sigint
    )
    deadline = time.time() + 60
    while time.time() < deadline and len(_children(proc.pid)) < 2:
        time.sleep(0.2)
    workers = _children(proc.pid)
    assert len(workers) == 2, "the trainer did not start its two workers"
    return proc, workers


def _gone_within(pids: list[int], seconds: float) -> bool:
    deadline = time.time() + seconds
    while time.time() < deadline:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.1)
    return False


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_kill_9_of_the_trainer_leaves_no_worker(tmp_path):
    proc, workers = _start_long_training(tmp_path)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    try:
        assert _gone_within(workers, 5.0), "workers outlived the killed trainer"
    finally:
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_ctrl_c_stops_the_trainer_and_its_workers_cleanly(tmp_path):
    proc, workers = _start_long_training(tmp_path)
    time.sleep(1.0)
    os.killpg(proc.pid, signal.SIGINT)  # what a terminal sends to the foreground group
    try:
        assert proc.wait(timeout=30) == 130
        err = proc.stderr.read().decode()
        assert "interrupted" in err and "Traceback" not in err
        assert _gone_within(workers, 5.0)
    finally:
        proc.kill()
        for w in workers:
            if _alive(w):
                os.kill(w, signal.SIGKILL)

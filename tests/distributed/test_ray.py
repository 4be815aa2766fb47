"""The Ray backend on a local 2-CPU cluster (loopback only): same results as the local
backends, retries after a killed worker, no orphaned workers after the driver dies.

All tests share one cluster (started once per test module, in one pytest-xdist group)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
import torch

ray = pytest.importorskip("ray")

from step_sim.distributed import RayRunner, RayVecEnv, connect, shutdown  # noqa: E402
from step_sim.parallel import InProcessRunner, LocalRunner, make_runner  # noqa: E402

pytestmark = pytest.mark.xdist_group("ray")


@pytest.fixture(scope="module")
def cluster():
    connect("local", num_cpus=2)
    yield "local"
    shutdown()


def _square(x: int) -> int:
    return x * x


def test_results_come_back_in_job_order_on_every_backend(cluster):
    jobs = list(range(7))
    want = [x * x for x in jobs]
    seen = []
    assert RayRunner(cluster, 2).map(_square, jobs, lambda i, r: seen.append(i)) == want
    assert sorted(seen) == jobs
    assert InProcessRunner().map(_square, jobs) == want
    assert LocalRunner(2, "fork").map(_square, jobs) == want
    assert isinstance(make_runner(2, cluster), RayRunner)


def _strip_wall(trial: dict) -> dict:
    return {k: v for k, v in trial.items() if k != "wall_s"}


def test_a_tiny_calibration_matches_the_local_pool(cluster):
    from step_sim.calibrate import plan_trials, run_trial

    plan = plan_trials(1, 0, (0,))[:2]
    local = InProcessRunner().map(run_trial, plan)
    remote = RayRunner(cluster, 2).map(run_trial, plan)
    assert [_strip_wall(t) for t in remote] == [_strip_wall(t) for t in local]


def test_a_two_update_training_run_matches_without_ray(cluster, tmp_path):
    from step_sim.rl.configs import get_config
    from step_sim.rl.overrides import apply_overrides
    from step_sim.rl.train import Trainer

    states = []
    for name, make_vec in (
        ("local", None),
        ("ray", lambda kw, n, w: RayVecEnv(kw, n, 2, cluster)),
    ):
        cfg = apply_overrides(get_config("tiny"), ["ppo_updates=2", "workers=2"])
        trainer = Trainer(cfg, tmp_path / name, make_vec=make_vec)
        trainer.run(progress=False)
        states.append(trainer.state())
        trainer.close()
    a, b = states
    for key, tensor in a["model"].items():
        assert torch.equal(tensor, b["model"][key]), key
    assert a["envs"] == b["envs"]
    assert a["rng"]["env"] == b["rng"]["env"]
    assert np.array_equal(a["prefs"], b["prefs"])
    assert {k: v for k, v in a["counters"].items() if k != "wall"} == {
        k: v for k, v in b["counters"].items() if k != "wall"
    }


def _pid_then_sleep(job: tuple[str, bool]) -> str:
    """With ``hang``, the first attempt publishes this worker's pid and hangs (the test
    kills it); a retry finds the pid file and returns at once."""
    marker, hang = job
    path = Path(marker)
    if not hang:
        return "no hang"
    if path.exists():
        return f"retried after {path.read_text()} was killed"
    path.write_text(str(os.getpid()))
    time.sleep(600)
    return "first attempt finished (the kill did not happen)"


def test_a_killed_worker_loses_no_job(cluster, tmp_path):
    marker = tmp_path / "pid"

    def kill_when_published():
        # a loaded 2-core machine has taken over 60 s to start the task's worker
        deadline = time.time() + 300
        while time.time() < deadline and not marker.exists():
            time.sleep(0.05)
        time.sleep(0.2)
        os.kill(int(marker.read_text()), signal.SIGKILL)

    killer = threading.Thread(target=kill_when_published, daemon=True)
    killer.start()
    out = RayRunner(cluster, 2).map(_pid_then_sleep, [(str(marker), True), ("", False)])
    killer.join(timeout=5)
    assert out[0].startswith("retried after") and out[1] == "no hang"


_DRIVER = """
import sys, time
from step_sim.distributed import RayRunner
def hang(path):
    import os; open(path, "a").write(f"{os.getpid()}\\n"); time.sleep(300)
RayRunner("local", 2).map(hang, [sys.argv[1]] * 2)
"""


def test_the_driver_dying_leaves_no_task_worker(tmp_path):
    pids = tmp_path / "pids"
    proc = subprocess.Popen([sys.executable, "-c", _DRIVER, str(pids)])
    deadline = time.time() + 120
    while time.time() < deadline and (not pids.exists() or len(pids.read_text().split()) < 2):
        time.sleep(0.2)
    workers = [int(p) for p in pids.read_text().split()]
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    deadline = time.time() + 30
    while time.time() < deadline and any(Path(f"/proc/{p}").exists() for p in workers):
        time.sleep(0.2)
    assert not any(Path(f"/proc/{p}").exists() for p in workers), "task workers outlived the driver"


@pytest.mark.slow
def test_a_physics_evaluation_matches_without_ray(cluster):
    from step_sim.bridge.physics_record import without_wall_clock
    from step_sim.bridge.play import play_all
    from step_sim.episodes import EpisodeSpec

    specs = [
        EpisodeSpec(policy="top-face-space", task="pack_buffer3", seed=0, index=i, max_items=2)
        for i in range(2)
    ]

    def strip(recs):
        return [without_wall_clock(r) for r in recs]

    assert strip(play_all(specs, 2, ray=cluster)) == strip(play_all(specs, 1))


def test_ctrl_c_stops_a_ray_map_and_its_task_workers(tmp_path):
    pids = tmp_path / "pids"
    driver = _DRIVER.replace(
        'RayRunner("local", 2).map(hang, [sys.argv[1]] * 2)',
        'try:\n    RayRunner("local", 2).map(hang, [sys.argv[1]] * 2)\n'
        "except KeyboardInterrupt:\n    sys.exit(130)",
    )
    # the driver starts as a terminal's foreground command does, with SIGINT at its
    # default: an ignored disposition is inherited through exec, and Python then never
    # raises KeyboardInterrupt (the pytest worker may have had SIGINT ignored by an earlier
    # test's library, as tests/rl/test_train_guards.py found; seen here once the suite's
    # scheduling put other tests before this one in the Ray group's worker)
    proc = subprocess.Popen(
        [sys.executable, "-c", driver, str(pids)],
        start_new_session=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.time() + 120
    while time.time() < deadline and (not pids.exists() or len(pids.read_text().split()) < 2):
        time.sleep(0.2)
    workers = [int(p) for p in pids.read_text().split()]
    os.kill(proc.pid, signal.SIGINT)  # the driver only: Ray's own processes are its business
    try:
        assert proc.wait(timeout=60) == 130
    finally:
        proc.kill()
    deadline = time.time() + 30
    while time.time() < deadline and any(Path(f"/proc/{p}").exists() for p in workers):
        time.sleep(0.2)
    assert not any(Path(f"/proc/{p}").exists() for p in workers), "task workers outlived Ctrl-C"

"""`step-sim bench dist`: Ray against the local pool, at 1 and 2 workers, in one run.

Workloads (the real job functions, not stand-ins):

* calibration trials: the first ``TRIALS`` trials of ``calibrate.plan_trials(1, seed)``
  (``calibrate.run_trial``), as trials per wall minute;
* physics episodes: ``EPISODES`` closed-loop pack_buffer3 episodes of ``top-face-space``
  capped at ``MAX_ITEMS`` actions (``bridge.play.play_record``), as episodes per hour;
* scheduling overhead: ``NOOP_TASKS`` empty Ray tasks, seconds per task.

Each (workload, backend, workers) runs once after an untimed warm-up (this process and
the Ray workers import and compile first, as a running cluster's workers would have);
the local backend at 1 worker is the
in-process loop, at 2 a spawn pool (episodes) or a fork pool (trials), as the commands
use them. Ray runs on a local cluster with 2 CPUs started for the benchmark (its start-up
is reported apart, not inside the rates). The scaling model extrapolates the measured
per-job time and per-task overhead to N nodes of ``cpus_per_node`` workers:
``speedup(N) = J t / (ceil(J / (N c)) t + J o / (N c))`` for J jobs of t seconds and o
seconds of overhead each, J = 1000 (a calibration with intervals, a real-world table).
"""

from __future__ import annotations

import math
import os
import time

TRIALS, EPISODES, MAX_ITEMS, NOOP_TASKS = 4, 2, 3, 200
QUICK = {"trials": 2, "episodes": 2, "max_items": 2, "noop": 50}
MODEL_JOBS = 1000
"""Jobs in the scaling model's workload."""


def _noop(x):
    return x


def _episode_specs(n: int, max_items: int, seed: int):
    from step_sim.episodes import EpisodeSpec

    return [
        EpisodeSpec(
            policy="top-face-space", task="pack_buffer3", seed=seed, index=i, max_items=max_items
        )
        for i in range(n)
    ]


def _timed_map(runner, fn, jobs) -> float:
    t0 = time.perf_counter()
    runner.map(fn, jobs)
    return time.perf_counter() - t0


def speedup(nodes: int, cpus: int, job_s: float, overhead_s: float, jobs: int = MODEL_JOBS):
    """The scaling model's speed-up over one worker (see the module docstring)."""
    slots = nodes * cpus
    return jobs * job_s / (math.ceil(jobs / slots) * job_s + jobs * overhead_s / slots)


def run(args) -> dict:
    from step_sim.bridge.play import play_record
    from step_sim.calibrate import plan_trials, run_trial
    from step_sim.distributed.cluster import connect, shutdown
    from step_sim.distributed.runner import RayRunner
    from step_sim.parallel import InProcessRunner, LocalRunner

    q = QUICK if args.quick else {"trials": TRIALS, "episodes": EPISODES,
                                  "max_items": MAX_ITEMS, "noop": NOOP_TASKS}  # fmt: skip
    trials = plan_trials(1, args.seed, (0,))[: q["trials"]]
    episodes = _episode_specs(q["episodes"], q["max_items"], args.seed)
    t0 = time.perf_counter()
    connect("local", num_cpus=2)
    ray_start_s = time.perf_counter() - t0
    out: dict = {"cpus": os.cpu_count(), "ray_start_s": round(ray_start_s, 2), "workload": q}
    try:
        # warm-up, untimed: this process and two Ray workers import and compile once (a
        # running cluster's workers are warm); the local pools start fresh per command
        InProcessRunner().map(run_trial, trials[:1])
        InProcessRunner().map(play_record, episodes[:1])
        RayRunner("local", 2).map(run_trial, trials[:2])
        RayRunner("local", 2).map(play_record, episodes[:2])
        overhead = _timed_map(RayRunner("local", 2), _noop, list(range(q["noop"]))) / q["noop"]
        out["ray_overhead_s_per_task"] = round(overhead, 5)
        rates: dict = {}
        for workers in (1, 2):
            backends = {
                "local": InProcessRunner() if workers == 1 else None,
                "ray": RayRunner("local", workers),
            }
            for name, runner in backends.items():
                trial_runner = runner or LocalRunner(workers, "fork")
                ep_runner = runner or LocalRunner(workers, "spawn")
                t_trials = _timed_map(trial_runner, run_trial, trials)
                t_eps = _timed_map(ep_runner, play_record, episodes)
                rates[f"{name}_w{workers}"] = {
                    "trials_per_min": round(60 * len(trials) / t_trials, 2),
                    "episodes_per_hour": round(3600 * len(episodes) / t_eps, 1),
                    "trial_s": round(t_trials / len(trials), 3),
                    "episode_s": round(t_eps / len(episodes), 3),
                }
        out["rates"] = rates
        out["ratios_ray_over_local"] = {
            f"w{w}": {
                k: round(rates[f"ray_w{w}"][k] / rates[f"local_w{w}"][k], 3)
                for k in ("trials_per_min", "episodes_per_hour")
            }
            for w in (1, 2)
        }
        one = rates["local_w1"]
        out["scaling_model"] = {
            "jobs": MODEL_JOBS,
            "cpus_per_node": 2,
            "speedup": {
                f"{job}_{n}_nodes": round(speedup(n, 2, one[f"{job}_s"], overhead), 1)
                for job in ("trial", "episode")
                for n in (8, 64)
            },
        }
    finally:
        shutdown()
    return out

"""Run independent jobs (calibration trials, physics episodes) on a backend, in order.

A :class:`Runner` maps a picklable top-level function over a list of picklable jobs and
returns the results in the jobs' order, whatever order they finish in, so a table or a
record never depends on the backend or the worker count. ``on_result(index, result)`` is
called as each one finishes (progress bars, logs).

Backends:

* ``workers == 1``: in this process (debugging, tests, no start-up cost);
* :class:`LocalRunner`: a process pool on this machine whose workers die with their
  parent (:func:`step_sim.workers.die_with_parent`);
* ``--ray local | ADDRESS``: :class:`step_sim.distributed.RayRunner`, the same map as Ray tasks
  on a local or remote cluster (the optional ``dist`` extra; only ``step_sim.distributed``
  imports ray).
"""

from __future__ import annotations

import multiprocessing as mp
import os
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from typing import Any, Protocol

from step_sim.errors import ConfigError

OnResult = Callable[[int, Any], None]

START_METHODS = ("fork", "spawn", "forkserver")


class Runner(Protocol):
    """Maps ``fn`` over ``jobs``; results in job order."""

    workers: int

    def map(self, fn: Callable, jobs: Sequence, on_result: OnResult | None = None) -> list: ...

    def close(self) -> None: ...


class InProcessRunner:
    """Runs every job here, one after the other."""

    workers = 1

    def map(self, fn: Callable, jobs: Sequence, on_result: OnResult | None = None) -> list:
        out = []
        for i, job in enumerate(jobs):
            out.append(fn(job))
            if on_result:
                on_result(i, out[-1])
        return out

    def close(self) -> None:
        pass


def _init_worker(parent_pid: int) -> None:
    from step_sim.workers import die_with_parent

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    die_with_parent(parent_pid)


class LocalRunner:
    """A pool of ``workers`` processes on this machine (``start``: fork / spawn)."""

    def __init__(self, workers: int, start: str = "spawn") -> None:
        if start not in START_METHODS:
            raise ConfigError(f"start method {start!r}; allowed: {', '.join(START_METHODS)}")
        self.workers = workers
        self.start = start

    def map(self, fn: Callable, jobs: Sequence, on_result: OnResult | None = None) -> list:
        ctx = mp.get_context(self.start)
        results: list = [None] * len(jobs)
        pool = ProcessPoolExecutor(
            self.workers, mp_context=ctx, initializer=_init_worker, initargs=(os.getpid(),)
        )
        with pool:
            pending = {pool.submit(fn, job): i for i, job in enumerate(jobs)}
            try:
                while pending:
                    done, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in done:
                        i = pending.pop(fut)
                        results[i] = fut.result()
                        if on_result:
                            on_result(i, results[i])
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                raise
        return results

    def close(self) -> None:
        pass


def with_progress(total: int, desc: str, then: OnResult | None = None):
    """An ``on_result`` that advances a tqdm bar (stderr) and calls ``then``; ``.close()``
    the returned callback's ``bar`` when done."""
    import sys

    from tqdm import tqdm

    bar = tqdm(total=total, desc=desc, unit="job", file=sys.stderr, leave=False)

    def on_result(i: int, result) -> None:
        bar.update(1)
        if then is not None:
            then(i, result)

    on_result.bar = bar
    return on_result


def make_runner(workers: int, ray: str | None = None, start: str = "spawn") -> Runner:
    """The runner for ``--workers`` / ``--ray`` (``ray``: None, ``"local"`` or an address)."""
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers {workers!r} must be an integer >= 1")
    if ray is not None:
        from step_sim.distributed import RayRunner  # the optional extra: a clear error without it

        return RayRunner(ray, workers)
    if workers == 1:
        return InProcessRunner()
    return LocalRunner(workers, start)

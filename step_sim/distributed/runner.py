"""Jobs as Ray tasks: the :class:`step_sim.parallel.Runner` protocol on a cluster.

Each job is one task, with at most ``workers`` in flight (``--workers`` means the same
with and without Ray; on a cluster, pass the cluster's CPU count) (``max_retries``: a worker process that dies mid-job, killed or
crashed, has its job run again elsewhere; a job is a pure function of its input, so the
retry gives the same result). Results are gathered as they finish and returned in job
order, so tables and records are byte-identical to the local pool's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

from step_sim.distributed.cluster import connect

MAX_RETRIES = 3
"""Times a task is re-run after its worker process died (Ray's system-failure retries)."""


class RayRunner:
    """Maps a function over jobs as Ray tasks on the cluster ``address`` connects to."""

    def __init__(self, address: str, workers: int, max_retries: int = MAX_RETRIES) -> None:
        self.ray = connect(address, num_cpus=workers if address == "local" else None)
        self.workers = workers
        self.max_retries = max_retries

    def map(self, fn: Callable, jobs: Sequence, on_result=None) -> list:
        ray = self.ray
        remote = ray.remote(num_cpus=1, max_retries=self.max_retries)(fn)
        results: list = [None] * len(jobs)
        index: dict = {}
        pending: list = []
        queue = iter(enumerate(jobs))
        try:
            while True:
                # at most ``workers`` jobs in flight: --workers means the same on every backend
                for i, job in queue:
                    ref = remote.remote(job)
                    index[ref] = i
                    pending.append(ref)
                    if len(pending) >= self.workers:
                        break
                if not pending:
                    break
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    i = index.pop(ref)
                    results[i] = ray.get(ref)
                    if on_result:
                        on_result(i, results[i])
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
        return results

    def close(self) -> None:
        pass

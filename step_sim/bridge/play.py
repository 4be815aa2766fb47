"""Many closed-loop episodes on a backend: one record per :class:`EpisodeSpec`, in order.

:func:`play_record` is the job (picklable, top level: it runs in pool workers and Ray
tasks); :func:`play_all` maps it over the specs with :mod:`step_sim.parallel` (this
process, a local pool, or Ray), so the records do not depend on the backend or the worker
count. Every record is validated before it is returned. Nothing is printed or written:
``on_record(index, record)`` lets the caller show progress.
"""

from __future__ import annotations

from collections.abc import Callable

from step_sim.episodes import EpisodeSpec


def play_record(spec: EpisodeSpec) -> dict:
    """One closed-loop episode's record, validated."""
    import torch

    torch.set_num_threads(1)
    from step_sim.bridge.closed_loop import run_closed_loop
    from step_sim.packing import validate_record

    rec = run_closed_loop(spec.build()).record
    validate_record(rec)
    return rec


def play_all(
    specs: list[EpisodeSpec],
    workers: int = 1,
    on_record: Callable[[int, dict], None] | None = None,
    ray: str | None = None,
) -> list[dict]:
    """Records of ``specs`` in order: ``workers`` processes (1: this one), or Ray tasks
    on the cluster ``ray`` names ("local" or an address)."""
    from step_sim.parallel import make_runner

    return make_runner(workers, ray).map(play_record, specs, on_record)

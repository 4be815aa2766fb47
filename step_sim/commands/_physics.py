"""What the physics commands (``episode --sim``, ``evaluate --sim``, ``demo``) share:
the episode spec from the parsed arguments, and printing / writing one episode."""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.commands._packing_args import episode_spec
from step_sim.episodes import EpisodeSpec, checkpoint_ref

DEFAULT_TASK = "pack_buffer3"


def physics_spec(args: argparse.Namespace, **overrides) -> EpisodeSpec:
    """The physics :class:`EpisodeSpec` of ``episode`` / ``evaluate`` arguments. The task
    fixes the buffer k; a ``--buffer`` other than the task's is noted and ignored."""
    from step_sim.sim.registry import TASKS

    task = getattr(args, "task", None) or DEFAULT_TASK
    if task in TASKS and getattr(args, "buffer", None) not in (None, TASKS[task].buffer_size):
        k = TASKS[task].buffer_size
        print(f"note: task {task} has a buffer of {k}; using k={k} (not --buffer {args.buffer})")
    fields = dict(buffer_size=None, task=task, max_items=getattr(args, "max_items", None))
    return episode_spec(args, **{**fields, **overrides})


def action_line(a: dict) -> str:
    """One printed line per executed action."""
    return (
        f"item {a['item']:3d} {a['face']:5s} L{a['level']} -> {a['outcome']}"
        f"{': ' + a['reason'] if a['reason'] else ''}: total {a['total_s']:.2f} s, "
        f"transport {a['transport_s']:.2f} s, reorient {a['reorient_s']:.2f} s, "
        f"retries {a['retries']}, settle {a['settle_mm']:.1f} mm, tilt {a['tilt_deg']:.1f} deg"
    )


def play_and_write(spec: EpisodeSpec, out: Path, verbose: bool = True) -> dict:
    """Play one closed-loop episode, print it, write record + metrics JSON; its metrics."""
    import json

    from step_sim.bridge.closed_loop import run_closed_loop
    from step_sim.bridge.metrics import METRICS_SCHEMA, episode_metrics
    from step_sim.files import check_writable_dir, write_json
    from step_sim.packing import validate_record, write_record

    check_writable_dir(out)
    episode = spec.build()
    result = run_closed_loop(episode, (lambda a: print(action_line(a))) if verbose else None)
    rec = result.record
    ckpt = checkpoint_ref(spec.checkpoint)
    if ckpt is not None:
        rec["checkpoint"] = ckpt
    validate_record(rec)
    stem = spec.stem(episode.env.placement.name)
    write_record(out / f"{stem}.json", rec)
    metrics = episode_metrics(rec)
    write_json(out / f"{stem}-metrics.json", {"schema": METRICS_SCHEMA, **metrics})
    print(json.dumps(metrics, indent=2))
    print(f"wrote {out / (stem + '.json')}" + (f" and {spec.video}" if spec.video else ""))
    return metrics

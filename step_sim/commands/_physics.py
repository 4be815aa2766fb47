"""What the physics commands (``episode --sim``, ``evaluate --sim``, ``demo``) share:
the episode spec from the parsed arguments, and printing / writing one episode."""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.episodes import EpisodeSpec

DEFAULT_TASK = "pack_buffer3"


def physics_spec(args: argparse.Namespace, **overrides) -> EpisodeSpec:
    """The physics :class:`EpisodeSpec` of ``episode`` / ``evaluate`` arguments. The task
    fixes the buffer k; a ``--buffer`` other than the task's is noted and ignored."""
    from step_sim.sim.registry import TASKS

    task = getattr(args, "task", None) or DEFAULT_TASK
    if task in TASKS and getattr(args, "buffer", None) not in (None, TASKS[task].buffer_size):
        k = TASKS[task].buffer_size
        print(f"note: task {task} has a buffer of {k}; using k={k} (not --buffer {args.buffer})")
    fields = dict(
        policy=args.policy,
        seed=args.seed,
        preference=tuple(args.preference),
        cost_model=args.cost_model,
        checkpoint=args.checkpoint,
        placement=getattr(args, "placement", None),
        simulations=getattr(args, "simulations", None),
        variable_share=getattr(args, "variable_share", None),
        task=task,
        max_items=getattr(args, "max_items", None),
    )
    fields.update(overrides)
    return EpisodeSpec(**fields)


def physics_stem(spec: EpisodeSpec, env, episodes: int = 1) -> str:
    """Output file stem of a physics run, unique for its inputs:
    ``{policy}-{task}-s{seed}-{hash}-sim``, ``hash`` the digest of everything that defines
    the episodes (``_packing_args.episode_inputs``: checkpoint and cost table file hashes,
    placement, preference, seed, the action limit, the start rule, the cell's face filter,
    the number of episodes)."""
    from step_sim.commands._packing_args import episode_inputs, inputs_digest

    inputs = episode_inputs(
        spec.policy, spec.k, spec.seed, env.placement.name, spec.cost_model, spec.checkpoint,
        spec.simulations, spec.variable_share, spec.preference, episodes, task=spec.task,
        max_items=spec.max_items, start_rule=spec.start_rule, cell_faces=spec.cell_faces,
    )  # fmt: skip
    return f"{spec.policy}-{spec.task}-s{spec.seed}-{inputs_digest(inputs)}-sim"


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
    from step_sim.bridge.metrics import episode_metrics
    from step_sim.commands._packing_args import checkpoint_ref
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
    stem = physics_stem(spec, episode.env)
    write_record(out / f"{stem}.json", rec)
    metrics = episode_metrics(rec)
    write_json(out / f"{stem}-metrics.json", metrics)
    print(json.dumps(metrics, indent=2))
    print(f"wrote {out / (stem + '.json')}" + (f" and {spec.video}" if spec.video else ""))
    return metrics

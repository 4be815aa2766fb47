"""`step-sim evaluate --sim`: whole closed-loop physics episodes in parallel processes,
printed as one physics row with 95 % intervals (``step_sim.bridge.metrics.physics_row``).

Episode i is ``EpisodeSpec(seed=S, index=i)``: its item stream, policy and physics seeds
come from ``SeedSequence(S).spawn(N)[i]``, so the records do not depend on ``--workers``.
``--workers 1`` plays in this process; more start a spawn pool whose workers die with the
parent (``step_sim.workers.die_with_parent``) and run one episode at a time each. Every record is
checked with ``validate_record`` before anything is written. ``--records D`` writes each
episode's record as it finishes into ``D/<stem>.partial/e<index>.json`` (a killed run keeps
them; ``--resume`` plays only the episodes missing there), then the records (one JSON list,
``<stem>.json``; the partial folder is removed) and the per-action CSV (so ``step-sim
validate D`` checks every JSON there); ``--json F`` writes the summary (the row with its
intervals, the workers actually used). The stem is unique for the run's inputs
(``EpisodeSpec.stem``).
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from dataclasses import replace
from pathlib import Path

from step_sim.commands._physics import physics_spec
from step_sim.episodes import EpisodeSpec, checkpoint_ref
from step_sim.errors import ConfigError


def play_all(
    specs: list[EpisodeSpec], workers: int, log=None, ray: str | None = None
) -> list[dict]:
    """``bridge.play.play_all`` with a progress bar and ``log(record)`` per episode."""
    from step_sim.bridge.play import play_all as play
    from step_sim.parallel import with_progress

    bar = with_progress(len(specs), "episodes", lambda _i, rec: log and log(rec))
    try:
        return play(specs, workers, bar, ray=ray)
    finally:
        bar.bar.close()


def write_actions_csv(path: Path, records: list[dict]) -> Path:
    from step_sim.bridge.metrics import ACTION_COLUMNS, action_rows
    from step_sim.files import atomic_writer

    with atomic_writer(path, newline="") as f:
        w = csv.DictWriter(f, fieldnames=ACTION_COLUMNS)
        w.writeheader()
        for rec in records:
            w.writerows(action_rows(rec))
    return Path(path)


def _partial_records(folder: Path, specs: list[EpisodeSpec]) -> dict[int, dict]:
    """The finished episodes of an interrupted run in ``folder`` (``e<index>.json``),
    each validated and checked to be the episode of its spec."""
    from step_sim.packing import load_records, validate_record

    done = {}
    for path in sorted(folder.glob("e*.json")):
        (rec,) = load_records(path)
        validate_record(rec)
        i = rec.get("sim", {}).get("episode")
        if not isinstance(i, int) or not 0 <= i < len(specs) or path.name != f"e{i:04d}.json":
            raise ConfigError(f"{str(path)!r} is not an episode of this run; delete it")
        if rec.get("seed_root") != specs[i].seed or rec.get("policy") is None:
            raise ConfigError(f"{str(path)!r} is not an episode of this run; delete it")
        done[i] = rec
    return done


def run_sim(args: argparse.Namespace) -> int:
    from step_sim.bridge.metrics import (
        NAME_WIDTH,
        decision_header,
        decision_text,
        physics_row,
        row_header,
        row_text,
    )
    from step_sim.files import check_writable, check_writable_dir, write_json
    from step_sim.packing import write_record

    if args.episodes < 1:
        raise ConfigError(f"--episodes {args.episodes} must be >= 1")
    if args.workers < 1:
        raise ConfigError(f"--workers {args.workers} must be >= 1")
    if args.resume and args.records is None:
        raise ConfigError("--resume reads the finished episodes under --records: pass it")
    t0 = time.perf_counter()
    base = physics_spec(args)
    first = base.build()  # a policy or checkpoint that does not load fails here, not in a worker
    stem = base.stem(first.env.placement.name, args.episodes)
    for folder, what in ((args.records, "--records"), (args.video_dir, "--video-dir")):
        if folder is not None:
            check_writable_dir(folder, what)
    if args.json is not None:
        check_writable(args.json, "--json")
    specs = [
        replace(
            base,
            index=i,
            video=None if args.video_dir is None else args.video_dir / f"{stem}-e{i}.mp4",
        )
        for i in range(args.episodes)
    ]
    partial = None if args.records is None else args.records / f"{stem}.partial"
    finished: dict[int, dict] = {}
    if partial is not None and partial.is_dir() and any(partial.iterdir()):
        if not args.resume:
            raise ConfigError(
                f"{str(partial)!r} holds the finished episodes of an interrupted run of "
                "these inputs: pass --resume to go on from them, or delete it"
            )
        finished = _partial_records(partial, specs)
        print(f"resuming: {len(finished)} of {len(specs)} episodes from {partial}")
    ckpt = checkpoint_ref(base.checkpoint)
    todo = [s for s in specs if s.index not in finished]
    used = min(args.workers, max(1, len(todo)))

    def log(rec):
        if ckpt is not None:
            rec["checkpoint"] = ckpt
        m = rec["sim"]
        if partial is not None:  # as it finishes: a killed run keeps it
            write_record(partial / f"e{m['episode']:04d}.json", rec)
        print(
            f"episode {m['episode']}: {len(m['actions'])} actions, "
            f"{m['outcomes']['placed']} on target, util {100 * rec['utilization']:.1f} %, "
            f"wall {m['wall_s']:.0f} s" + (f", stopped: {m['stopped']}" if m["stopped"] else ""),
            file=sys.stderr,
        )

    fresh = play_all(todo, used, log, ray=args.ray) if todo else []
    by_index = {**finished, **{s.index: r for s, r in zip(todo, fresh, strict=True)}}
    records = [by_index[i] for i in range(len(specs))]
    row = physics_row(records, seed=base.seed)
    name = args.name or f"{base.policy}-{base.task}"
    summary = {
        "name": name,
        "policy": base.policy,
        "task": base.task,
        "seed": base.seed,
        "preference": list(base.preference),
        "cost_model": base.cost_model.text(),
        "checkpoint": ckpt,
        "placement": records[0]["env"]["placement"],
        "max_items": base.max_items,
        **row,
        "wall_s": round(time.perf_counter() - t0, 2),
        "episode_wall_s": round(sum(r["sim"]["wall_s"] for r in records), 2),
        "workers": used,
        "resumed_episodes": len(finished),
    }
    width = max(NAME_WIDTH, len(name))
    print(row_header(width))
    print(row_text(name, row, width))
    print(decision_header(width))
    print(decision_text(name, row, width))
    if row["stopped_episodes"]:
        print(f"note: {row['stopped_episodes']} episode(s) stopped at the cell's box limit")
    if args.records is not None:
        write_record(args.records / f"{stem}.json", records)
        write_actions_csv(args.records / f"{stem}-actions.csv", records)
        if partial is not None and partial.is_dir():  # the list holds every episode now
            for path in partial.glob("e*.json"):
                path.unlink()
            partial.rmdir()
        print(f"wrote {len(records)} records and the per-action CSV to {args.records}")
    if args.json is not None:
        write_json(args.json, summary)
        print(f"wrote the summary to {args.json}")
    return 0

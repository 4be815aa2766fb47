"""`step-sim calibrate`: measure the time-cost table in physics (step-sim.costs/1).

Thin: parses, checks every input before any trial runs (one-line errors), runs
``step_sim.calibrate``, writes the table, trials and report, prints what it wrote.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.bins import PAPER_BIN
from step_sim.commands._ray import add_ray_argument

DEFAULT_OUT = Path("assets/costs/measured.json")
"""Where a full calibration writes its table (the shipped one, run from the project root)."""
QUICK_OUT = Path("out/calibrate/quick.json")
"""Where ``--quick`` writes its partial table unless ``--out`` says otherwise."""


def register(sub: argparse._SubParsersAction) -> None:
    from step_sim.calibrate.plan import DEFAULT_LOW_TRIALS

    p = sub.add_parser("calibrate", help="measure per-face/category action times in the cell")
    p.add_argument(
        "--trials", type=int, default=20, help="boxes per face x mass class (x surface x level)"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--out",
        type=Path,
        default=None,
        help=f"the table (default {DEFAULT_OUT}; with --quick {QUICK_OUT}, never the shipped "
        "table: a smoke run's partial table does not price episodes)",
    )
    p.add_argument("--workers", type=int, default=2, help="parallel worker processes")
    add_ray_argument(p, "the trials as Ray tasks")
    p.add_argument(
        "--levels",
        default="0",
        help="start speed levels, comma separated (0 = fastest: the load rule picks the "
        "carry's level; 0,2,4 = the old sweep)",
    )
    p.add_argument(
        "--low-trials",
        type=int,
        default=DEFAULT_LOW_TRIALS,
        help="one-cell-high boxes per side face (x surface), for low_box_faces",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke run for CI: 3 small-box top-face trials, a partial table (< 60 s)",
    )
    p.add_argument(
        "--resume",
        action="store_true",
        help="go on from the checkpoint of an interrupted run (<out stem>_partial.jsonl)",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="discard a checkpoint of another run at --out (its finished trials are lost), "
        "and let --quick replace a complete table",
    )
    p.add_argument(
        "--from-trials",
        type=Path,
        default=None,
        help="re-aggregate a saved *_trials.json into --out (no physics)",
    )
    p.add_argument(
        "--slot-boxes",
        type=int,
        default=0,
        help="boxes per face for the table's conveyor-slot term (each run alone and from "
        "every slot of pack_buffer3; 0 = no slot term)",
    )
    p.add_argument(
        "--slots-for",
        type=Path,
        default=None,
        help="run only the slot trials and write this existing table with their slot term to --out",
    )
    p.add_argument(
        "--drops-for",
        type=Path,
        default=None,
        help="run only the forced-level drop trials (load rule off, one attempt, top face, "
        "every level x surface) and write this existing table with their drop-rate curve "
        "(the 'drops' block) to --out",
    )
    p.add_argument(
        "--drop-carries",
        type=int,
        default=20,
        help="boxes per mass class of the drop trials (each at 6 levels x 3 surfaces)",
    )
    p.add_argument(
        "--start-carries",
        type=int,
        default=0,
        help="with --drops-for: also certify a start level per surface x mass class, "
        "carrying at it until this many boxes left the belt (189: the upper 95 %% Wilson "
        "bound of no drop is 2 %%; 0: the curve alone)",
    )
    p.add_argument(
        "--seal-scale",
        type=float,
        default=1.0,
        help="the cell's taped and labelled seal efficiencies times this (SealModel.scaled; "
        "smooth stays ideal; 1 = the shipped seal), for the main and the drop trials: the "
        "seal sensitivity study (experiments/seal_sensitivity.py)",
    )
    p.add_argument(
        "--bin",
        default=PAPER_BIN,
        help="the packing bin whose floor the main and slot trials' targets lie on, the "
        "cell laid out for it (step_sim.bins: paper, where the shipped tables were "
        "measured; whole, the physical tasks' grid)",
    )
    p.add_argument(
        "--height-for",
        type=Path,
        default=None,
        help="fit the target-height term on --height-from's episodes for this existing "
        "table and write it to --out (no physics)",
    )
    p.add_argument(
        "--height-from",
        type=Path,
        nargs="+",
        default=None,
        help="folders of closed-loop episode records (e*.json, searched recursively)",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.bins import grid_bin
    from step_sim.calibrate import calibrate, check_plan, parse_levels, rebuild, write_outputs
    from step_sim.calibrate.checkpoint import checkpoint_path
    from step_sim.calibrate.slots import calibrate_slots, slot_plan, write_slot_outputs
    from step_sim.errors import ConfigError
    from step_sim.files import check_writable

    if args.out is None:
        args.out = QUICK_OUT if args.quick else DEFAULT_OUT
    check_writable(args.out, "--out")
    if args.seal_scale != 1.0:  # the shipped seal needs no check (nor the cell's imports)
        _check_seal_scale(args)
    if args.quick and not args.overwrite:
        _refuse_complete_table(args.out)
    if args.from_trials is not None:
        paths = rebuild(args.from_trials, args.out)
        print("rebuilt " + ", ".join(str(p) for p in paths))
        return 0
    if args.height_for is not None or args.height_from is not None:
        return _height(args)
    levels = check_plan(args.trials, parse_levels(args.levels), args.low_trials)
    grid_bin(args.bin)  # a registered name, before any trial runs
    if args.bin != PAPER_BIN and args.drops_for is not None:
        raise ConfigError("--drops-for carries to the paper grid's floor; drop --bin")
    if args.workers < 1:
        raise ConfigError(f"--workers must be >= 1, got {args.workers}")
    if args.slot_boxes < 0 or (args.slots_for is not None and args.slot_boxes < 1):
        raise ConfigError(f"--slot-boxes must be >= 1 with --slots-for, >= 0 otherwise, "
                          f"got {args.slot_boxes}")  # fmt: skip
    if args.quick and (args.slot_boxes or args.slots_for is not None):
        raise ConfigError("--quick runs no slot trials; drop --slot-boxes / --slots-for "
                          "or --quick")  # fmt: skip
    if args.slot_boxes:
        slot_plan(args.slot_boxes, args.seed, args.bin)  # its range check, before any trial runs
    if args.drops_for is not None:
        return _drops(args)
    if args.slots_for is not None:
        return _add_term(
            args.slots_for, args.out, "slot", "slot runs", write_slot_outputs,
            lambda: calibrate_slots(
                args.slot_boxes, args.seed, args.workers, args.ray, bin_name=args.bin
            ),
        )  # fmt: skip
    checkpoint = checkpoint_path(args.out)
    table, results, wall = calibrate(
        args.trials, args.seed, args.workers, levels, ray=args.ray,
        low_trials=args.low_trials, quick=args.quick, checkpoint=checkpoint, resume=args.resume,
        overwrite=args.overwrite, seal_scale=args.seal_scale, bin_name=args.bin,
    )  # fmt: skip
    runs = []
    if args.slot_boxes:
        table["slot"], runs = calibrate_slots(
            args.slot_boxes, args.seed, args.workers, args.ray, bin_name=args.bin
        )
    paths = write_outputs(table, results, args.out)
    if runs:
        paths = (*paths, *write_slot_outputs(table, runs, args.out)[1:])
    checkpoint.unlink(missing_ok=True)  # the table holds every trial now
    print(f"{len(results)} trials in {wall:.0f} s; wrote " + ", ".join(str(p) for p in paths))
    return 0


def _check_seal_scale(args: argparse.Namespace) -> None:
    """``--seal-scale`` in range and with trials it changes, before any trial runs."""
    from step_sim.errors import ConfigError
    from step_sim.sim.gripper import check_seal_scale

    args.seal_scale = check_seal_scale(args.seal_scale)
    given = {"--from-trials": args.from_trials, "--height-for": args.height_for,
             "--slots-for": args.slots_for}  # fmt: skip
    used = [flag for flag, value in given.items() if value is not None]
    if used:
        raise ConfigError(
            f"--seal-scale is for the main and the drop trials; {used[0]} runs none that it "
            "changes (the slot trials grip smooth faces, which it leaves ideal)"
        )


def _drops(args: argparse.Namespace) -> int:
    """``--drops-for TABLE``: the drop trials alone, added to an existing table."""
    from step_sim.calibrate.drops import calibrate_drops, drop_plan, write_drop_outputs
    from step_sim.errors import ConfigError

    if args.quick or args.slots_for is not None or args.slot_boxes:
        raise ConfigError(
            "--drops-for runs the drop trials alone: drop --quick / --slot-boxes / --slots-for"
        )
    drop_plan(args.drop_carries, args.seed)  # its range check, before any trial runs
    if isinstance(args.start_carries, bool) or args.start_carries < 0:
        raise ConfigError(f"--start-carries {args.start_carries} must be an integer >= 0")
    if args.start_carries and args.seal_scale != 1.0:
        raise ConfigError(
            f"start levels are certified at the shipped seal: drop --start-carries or "
            f"--seal-scale {args.seal_scale:g}"
        )
    if args.out.resolve() == Path(args.drops_for).resolve():
        raise ConfigError(
            f"--out {str(args.out)!r} is the table --drops-for reads: write a new file"
        )
    return _add_term(
        args.drops_for, args.out, "drops", "drop trials", write_drop_outputs,
        lambda: calibrate_drops(
            args.drop_carries, args.seed, args.workers, args.ray,
            start_carries=args.start_carries, seal_scale=args.seal_scale,
        ),
    )  # fmt: skip


def _add_term(source: Path, out: Path, key: str, what: str, write, run) -> int:
    """Add a term to the existing table ``source``: check the table, ``run()`` its trials
    (-> block, runs), ``write`` the table with ``key`` = block to ``out`` beside the runs
    and their report."""
    from step_sim.files import read_json
    from step_sim.packing.costs import TableCost

    table = read_json(source, "cost table")
    TableCost(table, str(source))  # a valid table, before the trials
    block, runs = run()
    paths = write({**table, key: block}, runs, out)
    print(f"{len(runs)} {what} in {block['source']['wall_s']:.0f} s; wrote "
          + ", ".join(str(p) for p in paths))  # fmt: skip
    return 0


def _refuse_complete_table(out: Path) -> None:
    """ConfigError if ``out`` holds a complete cost table (the shipped one, say) that a
    ``--quick`` run's partial table would replace."""
    from step_sim.errors import ConfigError, RecordError
    from step_sim.files import read_json

    if not out.is_file():
        return
    try:
        table = read_json(out, "cost table")
    except RecordError:
        return  # not a table: check_writable already allowed replacing it
    source = table.get("source") if isinstance(table, dict) else None
    if isinstance(source, dict) and not source.get("quick"):
        n = source.get("n_trials", "?")
        raise ConfigError(
            f"--out {str(out)!r} holds a complete cost table ({n} trials); a --quick run's "
            f"3-trial table would replace it: pass another --out (default {QUICK_OUT}), or "
            "--overwrite"
        )


def _height(args: argparse.Namespace) -> int:
    """``--height-for TABLE --height-from DIR ...``: the table with its fitted height term."""
    from step_sim.calibrate.height import height_block, write_height_outputs
    from step_sim.errors import ConfigError
    from step_sim.files import read_json
    from step_sim.packing.costs import TableCost

    if args.height_for is None or not args.height_from:
        raise ConfigError("--height-for TABLE and --height-from DIR [DIR ...] go together")
    for d in args.height_from:
        if not d.is_dir():
            raise ConfigError(f"--height-from {str(d)!r} is not a folder of episode records")
    table = read_json(args.height_for, "cost table")
    TableCost(table, str(args.height_for))  # a valid table, before the records are read
    block = height_block(args.height_from, table, args.seed)
    paths = write_height_outputs({**table, "height": block}, args.out)
    print(f"height term from {block['n']} actions of {block['episodes']} episodes: "
          f"{block['offset']:+.3f} s {block['per_cell']:+.3f} s/cell; wrote "
          + ", ".join(str(p) for p in paths))  # fmt: skip
    return 0

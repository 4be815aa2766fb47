"""`step-sim validate PATH...`: re-check episode records from the JSON alone.

A path is a record file or a folder (every ``*.json`` below it, sorted). Every record of
every file is checked; the command prints one line per file (its count of valid and
invalid records, and the first problems), a total, and exits non-zero if any record or
file is invalid.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from step_sim.errors import ConfigError, RecordError

SHOWN_PER_FILE = 3
"""Problems printed per file (the count covers all of them)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="re-check episode record files or folders")
    p.add_argument(
        "paths", nargs="+", type=Path, help="record JSON (one or {'episodes': [...]}) or a folder"
    )
    p.set_defaults(func=run)


def record_files(paths: list[Path]) -> list[Path]:
    """The record files named by ``paths`` (folders expand to their ``*.json``, sorted)."""
    files = []
    for path in paths:
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.json") if p.is_file())
            if not found:
                raise ConfigError(f"folder {str(path)!r} holds no *.json record files")
            files += found
        elif path.exists():
            files.append(path)
        else:
            raise ConfigError(f"{str(path)!r} does not exist; expected a record file or a folder")
    return files


def run(args: argparse.Namespace) -> int:
    from step_sim.packing import load_records, validate_record

    n_ok = n_bad = bad_files = 0
    for path in record_files(args.paths):
        try:
            recs = load_records(path)
        except RecordError as exc:
            print(f"{path}: unreadable: {exc}", file=sys.stderr)
            bad_files += 1
            continue
        problems = []
        for i, rec in enumerate(recs):
            try:
                validate_record(rec)
            except RecordError as exc:
                problems.append(f"episode {i}: {exc}")
        n_ok += len(recs) - len(problems)
        n_bad += len(problems)
        verdict = "valid" if not problems else f"checked, {len(problems)} invalid"
        print(f"{path}: {len(recs)} record(s) {verdict}")
        for line in problems[:SHOWN_PER_FILE]:
            print(f"  {path}: {line}", file=sys.stderr)
        if len(problems) > SHOWN_PER_FILE:
            print(f"  ... and {len(problems) - SHOWN_PER_FILE} more", file=sys.stderr)
    print(f"total: {n_ok} valid, {n_bad} invalid record(s), {bad_files} unreadable file(s)")
    if n_bad or bad_files:
        raise RecordError(f"{n_bad} invalid record(s) and {bad_files} unreadable file(s)")
    return 0

"""`step-sim validate PATH...`: re-check episode records from the JSON alone.

A path is a record file or a folder (every ``*.json`` below it, sorted). Every record of
every file is checked; the command prints one line per file (its count of valid and
invalid records, and the first problems), a total, and exits non-zero if any record or
file is invalid. In a folder, a JSON file that declares one of the other step-sim schemas
this version writes (:data:`OTHER_SCHEMAS`: a store's ``meta.json``, a cost table, ...) is
no record file and is skipped, with a line saying so; a schema it does not know (another
version of the episode record, ``step-sim.episode/2``) is refused by name, not skipped,
and a record without its schema is still checked (and found invalid).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from step_sim.errors import ConfigError, RecordError

SHOWN_PER_FILE = 3
"""Problems printed per file (the count covers all of them)."""
OTHER_SCHEMAS = (
    "step-sim.store-meta/1",
    "step-sim.costs/1",
    "step-sim.reach/1",
    "step-sim.placement-weights/1",
    "step-sim.placement-cem-state/1",
    "step-sim.episode-metrics/1",
)
"""The step-sim file schemas that are not episode records (skipped in a folder)."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="re-check episode record files or folders")
    p.add_argument(
        "paths", nargs="+", type=Path, help="record JSON (one or {'episodes': [...]}) or a folder"
    )
    p.set_defaults(func=run)


def record_files(paths: list[Path]) -> list[tuple[Path, bool]]:
    """(file, found in a folder) for the files named by ``paths`` (folders expand to
    their ``*.json``, sorted)."""
    files = []
    for path in paths:
        if path.is_dir():
            found = sorted(p for p in path.rglob("*.json") if p.is_file())
            if not found:
                raise ConfigError(f"folder {str(path)!r} holds no *.json record files")
            files += [(p, True) for p in found]
        elif path.exists():
            files.append((path, False))
        else:
            raise ConfigError(f"{str(path)!r} does not exist; expected a record file or a folder")
    return files


def run(args: argparse.Namespace) -> int:
    from step_sim.files import read_json
    from step_sim.packing import validate_record
    from step_sim.packing.records import RECORD_SCHEMA, records_in

    n_ok = n_bad = bad_files = skipped = 0
    for path, in_folder in record_files(args.paths):
        try:
            data = read_json(path, "record file")
            other = _other_schema(data, RECORD_SCHEMA)
            if other and other not in OTHER_SCHEMAS:
                raise RecordError(
                    f"unknown schema {other!r}: this step-sim reads {RECORD_SCHEMA} records "
                    f"(and skips {', '.join(OTHER_SCHEMAS)})"
                )
            if in_folder and other:
                print(f"{path}: skipped, not an episode record (schema {other!r})")
                skipped += 1
                continue
            recs = records_in(data, path)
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
    print(
        f"total: {n_ok} valid, {n_bad} invalid record(s), {bad_files} unreadable file(s)"
        + (f", {skipped} other step-sim file(s) skipped" if skipped else "")
    )
    if n_bad or bad_files:
        raise RecordError(f"{n_bad} invalid record(s) and {bad_files} unreadable file(s)")
    return 0


def _other_schema(data, record_schema: str) -> str | None:
    """The schema a file's top-level object declares, where it is another step-sim one."""
    if not isinstance(data, dict):
        return None
    schema = data.get("schema")
    if isinstance(schema, str) and schema.startswith("step-sim.") and schema != record_schema:
        return schema
    return None

"""`step-sim validate FILE...`: re-check episode records from the JSON alone."""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.errors import RecordError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("validate", help="re-check episode record files")
    p.add_argument("files", nargs="+", type=Path, help="record JSON (one or {'episodes': [...]})")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.packing import load_records, validate_record

    for path in args.files:
        recs = load_records(path)
        for i, rec in enumerate(recs):
            try:
                validate_record(rec)
            except RecordError as exc:
                raise RecordError(f"{path} episode {i}: {exc}") from None
        print(f"{path}: {len(recs)} record(s) valid")
    return 0

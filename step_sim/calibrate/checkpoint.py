"""The checkpoint of a running calibration, so that a long run resumes after an interruption.

Next to the table (``<out stem>_partial.jsonl``) a run appends one JSON line per finished
trial, flushed as it lands: a header line first (schema, the code commit the trials run,
the plan's hash), then ``{"key": ..., "result": ...}`` lines. ``step-sim calibrate
--resume`` reads it back and runs only the trials it lacks; the file is removed once the
table is written. A resume refuses a checkpoint whose trials ran other code or another
plan (their figures would mix), and one that is corrupt; a torn last line (the run was
killed while writing it) is cut off before the resume appends, and that trial runs again.
A checkpoint belongs to one plan: a run of another plan (``--quick`` or not) on its
``--out`` is refused unless ``--overwrite`` discards it.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from step_sim.errors import ConfigError
from step_sim.files import parse_json

SCHEMA = "step-sim.calibration-checkpoint/1"


def checkpoint_path(out: Path) -> Path:
    """Where the checkpoint of a calibration writing ``out`` lives."""
    out = Path(out)
    return out.with_name(out.stem + "_partial.jsonl")


def trial_key(trial: dict) -> str:
    """A planned trial's identity: its planned keys as canonical JSON."""
    return json.dumps(trial, sort_keys=True, default=list, separators=(",", ":"))


def plan_hash(plan: list[dict]) -> str:
    """First 16 hex digits of the SHA-256 of the plan's trial keys, in order."""
    h = hashlib.sha256("\n".join(trial_key(t) for t in plan).encode())
    return h.hexdigest()[:16]


def _rows(path: Path) -> tuple[list, int]:
    """The parsed lines of the checkpoint and the byte length of its sound prefix: a last
    line cut short by a kill (no newline, or not JSON) is left out of both."""
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read the calibration checkpoint {str(path)!r}: {exc}") from None
    lines = data.split(b"\n")
    if lines and lines[-1] == b"":
        lines.pop()  # the newline that ends the last complete line
    torn = not data.endswith(b"\n")  # the last line never got its newline
    rows, good = [], 0
    for n, raw in enumerate(lines):
        last = n == len(lines) - 1
        try:
            if last and torn:
                raise ConfigError("torn")
            rows.append(
                parse_json(
                    raw.decode("utf-8", "replace"), f"line {n + 1}", ConfigError, allow_nan=True
                )
            )
        except ConfigError:
            if last and n > 0:
                break  # a torn last line: dropped, that trial runs again
            raise ConfigError(
                f"calibration checkpoint {str(path)!r} line {n + 1} is not JSON"
            ) from None
        good += len(raw) + 1
    return rows, good


def read_header(path: Path) -> dict | None:
    """The header of the checkpoint at ``path`` (None: not a calibration checkpoint)."""
    try:
        rows, _ = _rows(path)
    except ConfigError:
        return None
    head = rows[0] if rows else None
    return head if isinstance(head, dict) and head.get("schema") == SCHEMA else None


def load(path: Path, commit: str, plan: list[dict]) -> dict[str, dict]:
    """The finished trials of the checkpoint at ``path`` by key; ConfigError when it ran
    other code or another plan, or is corrupt."""
    path = Path(path)
    rows, _ = _rows(path)
    if not rows or not isinstance(rows[0], dict) or rows[0].get("schema") != SCHEMA:
        raise ConfigError(f"{str(path)!r} is not a calibration checkpoint (schema {SCHEMA})")
    head = rows[0]
    if head.get("commit") != commit:
        raise ConfigError(
            f"checkpoint {str(path)!r} ran commit {head.get('commit')}, this checkout is "
            f"{commit}: its trials would mix with other code's; delete it to start afresh"
        )
    if head.get("plan") != plan_hash(plan):
        raise ConfigError(
            f"checkpoint {str(path)!r} is for another plan (--quick, --trials, --seed, "
            "--levels, --low-trials or --seal-scale differ): pass the same arguments, or "
            f"--overwrite to discard its {len(rows) - 1} finished trial(s)"
        )
    keys = {trial_key(t) for t in plan}
    done = {}
    for n, row in enumerate(rows[1:], start=2):
        if not isinstance(row, dict) or row.get("key") not in keys or "result" not in row:
            raise ConfigError(f"calibration checkpoint {str(path)!r} line {n}: not a planned trial")
        done[row["key"]] = row["result"]
    return done


def repair(path: Path) -> None:
    """Cut a torn last line off the checkpoint at ``path`` (so appending starts on a line
    of its own; :func:`load` already left that trial out)."""
    path = Path(path)
    _, good = _rows(path)
    if good < path.stat().st_size:
        with open(path, "r+b") as f:
            f.truncate(good)
            f.flush()
            os.fsync(f.fileno())


class Writer:
    """Appends finished trials to a checkpoint (a fresh one unless ``resume``, which
    first cuts a torn last line off the old one). Missing folders are created."""

    def __init__(self, path: Path, commit: str, plan: list[dict], resume: bool):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if resume:
            repair(self.path)
        else:
            self._write("w", {"schema": SCHEMA, "commit": commit, "plan": plan_hash(plan)})

    def add(self, trial: dict, result: dict) -> None:
        self._write("a", {"key": trial_key(trial), "result": result})

    def _write(self, mode: str, row: dict) -> None:
        with open(self.path, mode) as f:
            f.write(json.dumps(row, default=str) + "\n")
            f.flush()
            os.fsync(f.fileno())

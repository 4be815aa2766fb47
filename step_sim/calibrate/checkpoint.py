"""The checkpoint of a running calibration, so that a long run resumes after an interruption.

Next to the table (``<out stem>_partial.jsonl``) a run appends one JSON line per finished
trial, flushed as it lands: a header line first (schema, the code commit the trials run,
the plan's hash), then ``{"key": ..., "result": ...}`` lines. ``step-sim calibrate
--resume`` reads it back and runs only the trials it lacks; the file is removed once the
table is written. A resume refuses a checkpoint whose trials ran other code or another
plan (their figures would mix), and one that is corrupt; a torn last line (the run was
killed while writing it) is dropped, and that trial runs again.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

from step_sim.errors import ConfigError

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


def load(path: Path, commit: str, plan: list[dict]) -> dict[str, dict]:
    """The finished trials of the checkpoint at ``path`` by key; ConfigError when it ran
    other code or another plan, or is corrupt."""
    path = Path(path)
    try:
        lines = path.read_text().splitlines()
    except OSError as exc:
        raise ConfigError(f"cannot read the calibration checkpoint {str(path)!r}: {exc}") from None
    rows = []
    for n, line in enumerate(lines):
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            if n == len(lines) - 1 and n > 0:
                break  # a torn last line: that trial runs again
            raise ConfigError(
                f"calibration checkpoint {str(path)!r} line {n + 1} is not JSON"
            ) from None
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
            f"checkpoint {str(path)!r} is for another plan (--trials, --seed, --levels, "
            "--low-trials differ); delete it or pass the same arguments"
        )
    keys = {trial_key(t) for t in plan}
    done = {}
    for n, row in enumerate(rows[1:], start=2):
        if not isinstance(row, dict) or row.get("key") not in keys or "result" not in row:
            raise ConfigError(f"calibration checkpoint {str(path)!r} line {n}: not a planned trial")
        done[row["key"]] = row["result"]
    return done


class Writer:
    """Appends finished trials to a checkpoint (a fresh one unless ``resume``)."""

    def __init__(self, path: Path, commit: str, plan: list[dict], resume: bool):
        self.path = Path(path)
        if not resume:
            self._write("w", {"schema": SCHEMA, "commit": commit, "plan": plan_hash(plan)})

    def add(self, trial: dict, result: dict) -> None:
        self._write("a", {"key": trial_key(trial), "result": result})

    def _write(self, mode: str, row: dict) -> None:
        with open(self.path, mode) as f:
            f.write(json.dumps(row, default=str) + "\n")
            f.flush()
            os.fsync(f.fileno())

"""What a training run keeps beside its weights, the same for both learners: the CSV log,
when a checkpoint is due, and the RNG states a checkpoint carries.

The log (``<out>/log.csv``) gets one row per logged update, appended and flushed, so a
killed run loses at most the row being written. A resumed run first drops the rows past
its checkpoint (and a row torn by the kill), which it then writes again: the log of a
killed-and-resumed run equals an uninterrupted one's. Checkpoints themselves are written
atomically by :func:`step_sim.rl.checkpoint.save_checkpoint`.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import torch

from step_sim.files import atomic_writer

Generator = np.random.Generator | torch.Generator


class CsvLog:
    """A run's CSV log with a fixed header ``fields`` (the first is the update number)."""

    def __init__(self, path: str | Path, fields: Sequence[str]) -> None:
        self.path = Path(path)
        self.fields = list(fields)

    def start(self) -> None:
        """A fresh log holding only the header (atomically replaces any old one)."""
        with atomic_writer(self.path, newline="") as f:
            csv.DictWriter(f, self.fields).writeheader()

    def ensure(self) -> None:
        """The header, if there is no log yet."""
        if not self.path.exists():
            self.start()

    def truncate(self, update: int) -> None:
        """Keep only the complete rows of updates <= ``update`` (a resume's checkpoint)."""
        if not self.path.exists():
            return
        with self.path.open(newline="") as f:
            rows = list(csv.DictReader(f))
        key = self.fields[0]
        # a row torn by a kill mid-append has missing fields: it is dropped with the rows
        # past the checkpoint, which the resumed run writes again
        keep = [
            r
            for r in rows
            if None not in r.values() and (r.get(key) or "").isdigit() and int(r[key]) <= update
        ]
        with atomic_writer(self.path, newline="") as f:
            w = csv.DictWriter(f, self.fields)
            w.writeheader()
            w.writerows(keep)

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one row (the header first if the log does not exist) and flush it."""
        self.ensure()
        with self.path.open("a", newline="") as f:
            csv.DictWriter(f, self.fields).writerow(row)


def checkpoint_due(update: int, every: int, end: int | None = None) -> bool:
    """Whether update ``update`` writes a checkpoint: every ``every`` updates and at ``end``."""
    return update % every == 0 or update == end


def rng_states(rngs: Mapping[str, Generator]) -> dict[str, Any]:
    """The states of named numpy / torch generators, for a checkpoint."""
    return {
        k: g.get_state() if isinstance(g, torch.Generator) else g.bit_generator.state
        for k, g in rngs.items()
    }


def restore_rngs(rngs: Mapping[str, Generator], states: Mapping[str, Any]) -> None:
    """Set each named generator to its state in ``states`` (KeyError if one is missing)."""
    for k, g in rngs.items():
        if isinstance(g, torch.Generator):
            g.set_state(states[k])
        else:
            g.bit_generator.state = states[k]


def episode_means(ends: Sequence) -> dict[str, float]:
    """The log's episode columns over the recent episode ends: utilization, time and item
    count, and utilization and time of those at w_space >= 0.8 (NaN without episodes)."""
    hi = [e for e in ends if e.preference and e.preference[0] >= 0.8]

    def mean(xs):
        return float(np.mean(xs)) if xs else float("nan")

    return {
        "util_mean": mean([e.utilization for e in ends]),
        "time_mean": mean([e.total_time for e in ends]),
        "num_mean": mean([e.num for e in ends]),
        "util_hi_w": mean([e.utilization for e in hi]),
        "time_hi_w": mean([e.total_time for e in hi]),
    }


class TensorBoard:
    """The log rows as TensorBoard scalars under ``path`` when tensorboard is installed
    (it is not a dependency); without it every call does nothing."""

    def __init__(self, path: Path):
        try:
            from torch.utils.tensorboard import SummaryWriter
        except ImportError:
            self.writer = None
        else:
            self.writer = SummaryWriter(str(path))

    def add_row(self, row: Mapping[str, Any], step: int) -> None:
        if self.writer is not None:
            for key, val in row.items():
                if isinstance(val, int | float):
                    self.writer.add_scalar(key, val, step)

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()

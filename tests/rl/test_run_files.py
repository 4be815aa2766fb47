"""A run's log, checkpoint cadence and RNG states (rl/run_files.py)."""

import csv

import numpy as np
import pytest
import torch

from step_sim.rl.run_files import CsvLog, checkpoint_due, restore_rngs, rng_states

FIELDS = ["update", "loss"]


def _rows(path):
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_log_appends_under_one_header_and_a_resume_drops_rows_past_the_checkpoint(tmp_path):
    log = CsvLog(tmp_path / "log.csv", FIELDS)
    log.ensure()
    for u in range(1, 5):
        log.append({"update": u, "loss": 0.5 / u})
    log.ensure()  # an existing log is kept
    with log.path.open("a") as f:
        f.write("5,")  # torn by a kill mid-append
    assert log.path.read_text().count("update,loss") == 1
    log.truncate(2)  # resumed from the checkpoint of update 2
    assert [r["update"] for r in _rows(log.path)] == ["1", "2"]
    log.append({"update": 3, "loss": 0.25})
    assert [(r["update"], r["loss"]) for r in _rows(log.path)] == [
        ("1", "0.5"), ("2", "0.25"), ("3", "0.25"),
    ]  # fmt: skip


def test_truncate_drops_a_torn_row_even_before_the_checkpoint(tmp_path):
    path = tmp_path / "log.csv"
    path.write_text("update,loss\r\n1,0.5\r\n2\r\n")
    CsvLog(path, FIELDS).truncate(10)
    assert _rows(path) == [{"update": "1", "loss": "0.5"}]
    CsvLog(tmp_path / "none.csv", FIELDS).truncate(3)  # no log yet: nothing to do
    assert not (tmp_path / "none.csv").exists()


def test_start_replaces_an_old_log(tmp_path):
    log = CsvLog(tmp_path / "log.csv", FIELDS)
    log.append({"update": 7, "loss": 1})
    log.start()
    assert _rows(log.path) == [] and log.path.read_bytes() == b"update,loss\r\n"


def test_checkpoint_due():
    assert [u for u in range(1, 12) if checkpoint_due(u, 4, 11)] == [4, 8, 11]
    assert [u for u in range(1, 9) if checkpoint_due(u, 3)] == [3, 6]


def test_rng_states_restore_every_generator():
    rngs = {"np": np.random.default_rng(3), "torch": torch.Generator().manual_seed(4)}
    saved = rng_states(rngs)
    first = (rngs["np"].random(3), torch.rand(3, generator=rngs["torch"]))
    fresh = {"np": np.random.default_rng(), "torch": torch.Generator()}
    restore_rngs(fresh, saved)
    assert np.array_equal(fresh["np"].random(3), first[0])
    assert torch.equal(torch.rand(3, generator=fresh["torch"]), first[1])
    with pytest.raises(KeyError):
        restore_rngs({"other": np.random.default_rng()}, saved)

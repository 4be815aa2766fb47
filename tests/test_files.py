"""The atomic writer, strict JSON output and the up-front writability probe."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from step_sim.errors import ConfigError, RecordError
from step_sim.files import (
    atomic_writer,
    check_writable,
    check_writable_dir,
    first_nonfinite,
    nan_to_none,
    read_json,
    write_json,
    write_text,
)

_HALF_WRITER = textwrap.dedent(
    """
    import sys, time
    from step_sim.files import atomic_writer
    with atomic_writer(sys.argv[1]) as f:
        f.write("NEW" * 100000)
        f.flush()
        print("half-written", flush=True)
        time.sleep(60)
        f.write("rest")
    """
)


def test_writer_killed_mid_write_leaves_the_old_file_intact(tmp_path):
    target = tmp_path / "records.json"
    target.write_text('{"old": true}\n')
    proc = subprocess.Popen(
        [sys.executable, "-c", _HALF_WRITER, str(target)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert proc.stdout.readline().strip() == "half-written"
        assert target.read_text() == '{"old": true}\n'  # a reader mid-write sees the old file
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        proc.kill()
    assert target.read_text() == '{"old": true}\n'
    assert [p.name for p in tmp_path.iterdir() if p.name != target.name][0].endswith(".tmp")


def test_an_exception_inside_the_writer_keeps_the_old_file(tmp_path):
    target = tmp_path / "t.txt"
    write_text(target, "old")
    with pytest.raises(ZeroDivisionError), atomic_writer(target) as f:
        f.write("new")
        raise ZeroDivisionError
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]  # the temp file is removed


def test_write_json_refuses_nan_and_names_where_it_is(tmp_path):
    with pytest.raises(RecordError, match=r"\['utilization'\] is nan"):
        write_json(tmp_path / "r.json", {"utilization": float("nan")})
    assert not (tmp_path / "r.json").exists()
    assert first_nonfinite({"a": [1.0, float("inf")]}) == "value['a'][1] is inf"
    assert nan_to_none({"a": [float("nan"), 2.0]}) == {"a": [None, 2.0]}


def test_read_json_gives_one_line_errors(tmp_path):
    bad = tmp_path / "latin1.json"
    bad.write_bytes(b'{"name": "caf\xe9"}')
    with pytest.raises(RecordError, match="not UTF-8"):
        read_json(bad, "record file")
    with pytest.raises(RecordError, match="is a folder"):
        read_json(tmp_path, "record file")
    nan = tmp_path / "nan.json"
    nan.write_text('{"utilization": NaN}')
    with pytest.raises(RecordError, match="NaN is not JSON"):
        read_json(nan, "record file")
    assert read_json(_write(tmp_path / "ok.json", {"a": 1}), "x") == {"a": 1}


def _write(path: Path, data) -> Path:
    path.write_text(json.dumps(data))
    return path


def test_check_writable_refuses_before_work(tmp_path):
    a_file = tmp_path / "file"
    a_file.write_text("x")
    with pytest.raises(ConfigError, match="is a file, not a folder"):
        check_writable_dir(a_file / "records", "--records")
    with pytest.raises(ConfigError, match="is a folder"):
        check_writable(tmp_path, "--json")
    with pytest.raises(ConfigError, match="exists; refusing"):
        check_writable(a_file, "--out", overwrite=False)
    assert check_writable(tmp_path / "new" / "deeper" / "x.json") == tmp_path / "new" / "deeper"
    assert not (tmp_path / "new").exists()  # the probe creates nothing


def test_a_read_only_folder_is_refused(tmp_path):
    if os.geteuid() == 0:  # root writes through permission bits: use a read-only mount
        target = Path("/sys/step-sim-probe/records")
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        target = ro / "records"
    with pytest.raises(ConfigError, match="is not writable"):
        check_writable_dir(target, "--records")

"""Bad input to the commands fails in one line before work starts (hardening probes)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from step_sim.cli import main
from step_sim.errors import ConfigError
from step_sim.packing.preference import check_preference, parse_preference

EVAL = ["evaluate", "--policy", "top-face-space", "--buffer", "1", "--episodes", "1"]


@pytest.mark.parametrize(
    "text, message",
    [
        ("nan,0.5", "must be finite"),
        ("inf,0.5", "must be finite"),
        ("1,1", "must sum to 1"),
        ("0.3,0.4", "must sum to 1"),
        ("-0.5,1.5", "must be >= 0"),
        ("0.5", "must have 2 weights"),
        ("a,b", "two numbers"),
    ],
)
def test_preferences_off_the_simplex_are_refused(text, message, capsys):
    with pytest.raises(ConfigError, match=message):
        parse_preference(text)
    with pytest.raises(SystemExit) as exit_:
        main([*EVAL, f"--preference={text}"])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_preferences_on_the_simplex_keep_their_exact_values():
    assert parse_preference("0.95,0.05").tolist() == [0.95, 0.05]
    assert check_preference(np.float32([0.9, 0.1])).dtype == np.float64


def _records(tmp_path: Path) -> Path:
    out = tmp_path / "recs"
    assert main([*EVAL, "--episodes", "2", "--records", str(out)]) == 0
    return out


def test_validate_takes_folders_and_counts_every_record(tmp_path, capsys):
    folder = _records(tmp_path)
    good = next(folder.glob("*.json"))
    data = json.loads(good.read_text())
    data["episodes"][1]["total_time"] += 1.0
    (folder / "sub").mkdir()
    (folder / "sub" / "edited.json").write_text(json.dumps(data))
    (folder / "latin1.json").write_bytes(b'{"schema": "caf\xe9"}')
    capsys.readouterr()
    assert main(["validate", str(folder)]) == 2
    out, err = capsys.readouterr()
    assert "total: 3 valid, 1 invalid record(s), 1 unreadable file(s)" in out
    assert "episode 1: invalid episode record: total_time" in err
    assert "not UTF-8" in err and "Traceback" not in err
    assert main(["validate", str(good)]) == 0


@pytest.mark.parametrize("flag", ["--records", "--json"])
def test_unwritable_outputs_fail_before_any_episode(tmp_path, capsys, flag):
    blocker = tmp_path / "a-file"
    blocker.write_text("x")
    target = blocker / "out" if flag == "--records" else tmp_path  # a file / a folder in the way
    assert main([*EVAL, "--episodes", "500", flag, str(target)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"step-sim evaluate: error: {flag}") and err.count("\n") == 1


def test_a_read_only_records_folder_fails_before_any_episode(tmp_path, capsys):
    if os.geteuid() == 0:
        target = "/sys/step-sim-probe"
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        target = str(ro / "recs")
    assert main([*EVAL, "--episodes", "500", "--records", target]) == 2
    assert "is not writable" in capsys.readouterr().err


def test_record_names_tell_cost_models_apart(tmp_path):
    table = tmp_path / "costs.json"
    table.write_text(Path("assets/costs/measured.json").read_text())
    out = tmp_path / "recs"
    assert main([*EVAL, "--records", str(out)]) == 0
    assert main([*EVAL, "--records", str(out), "--cost-model", str(table)]) == 0
    names = sorted(p.name for p in out.iterdir())
    assert len(names) == 2, names
    # a different table under the same file name gets another name again
    data = json.loads(table.read_text())
    data["scale"] = 99.0
    table.write_text(json.dumps(data))
    assert main([*EVAL, "--records", str(out), "--cost-model", str(table)]) == 0
    assert len(list(out.iterdir())) == 3


def test_import_step_sim_registers_the_gymnasium_env():
    code = (
        "import gymnasium, step_sim\n"
        "env = gymnasium.make('step_sim/Packing-v0', buffer_size=2)\n"
        "obs, _ = env.reset(seed=0)\n"
        "import sys; sys.exit(0 if 'step_sim.packing' in sys.modules else 1)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_validate_skips_another_step_sim_schema_in_a_folder_only(tmp_path, capsys):
    folder = _records(tmp_path)
    meta = folder / "meta.json"
    meta.write_text(json.dumps({"schema": "step-sim.store-meta/1", "episodes": {}}))
    (folder / "noschema.json").write_text(json.dumps({"episodes_played": 3}))
    capsys.readouterr()
    assert main(["validate", str(folder)]) == 2  # the file without a schema is checked
    out = capsys.readouterr().out
    assert "meta.json: skipped, not an episode record (schema 'step-sim.store-meta/1')" in out
    assert "2 valid, 1 invalid record(s), 0 unreadable file(s), 1 other" in out
    (folder / "noschema.json").unlink()
    assert main(["validate", str(folder)]) == 0
    assert main(["validate", str(meta)]) == 2  # named: it is checked, and is no record

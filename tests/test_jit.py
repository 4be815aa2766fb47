"""Compiled kernels are cached in a user cache folder, never inside the installed package
(issue 31, row 16)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import step_sim

PACKAGE = Path(step_sim.__file__).resolve().parent
SCRIPT = (
    "import numpy as np, numba\n"
    "from step_sim.packing._kernels import _cross\n"
    "assert _cross(0, 0, 1, 0, 0, 1) == 1\n"
    "print(numba.config.CACHE_DIR)\n"
)


def _run(tmp_path, **env):
    clean = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", "XDG_CACHE_HOME")}
    clean.pop("STEP_SIM_NO_NUMBA", None)
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True,
                          env={**clean, "HOME": str(tmp_path), **env}, timeout=120)  # fmt: skip
    assert done.returncode == 0, done.stderr
    return Path(done.stdout.strip().splitlines()[-1])


def test_kernels_cache_in_the_user_cache_folder(tmp_path):
    pytest.importorskip("numba")
    before = set((PACKAGE / "packing" / "__pycache__").glob("*.nb*"))
    where = _run(tmp_path, XDG_CACHE_HOME=str(tmp_path / "xdg"))
    assert where == tmp_path / "xdg" / "step-sim" / "numba"
    assert list(where.rglob("*_kernels._cross*.nbi")), sorted(where.rglob("*"))
    assert set((PACKAGE / "packing" / "__pycache__").glob("*.nb*")) <= before
    assert _run(tmp_path) == tmp_path / ".cache" / "step-sim" / "numba"  # XDG unset: ~/.cache


def test_a_numba_cache_dir_of_the_user_wins(tmp_path):
    pytest.importorskip("numba")
    assert _run(tmp_path, NUMBA_CACHE_DIR=str(tmp_path / "mine")) == tmp_path / "mine"

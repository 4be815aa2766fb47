"""Every module of the package and the tests is one ruff reads (``make lint``): no folder
falls under an exclude pattern (ruff's defaults exclude any folder named ``dist``)."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUFF = Path(sys.executable).with_name("ruff")


@pytest.mark.skipif(not RUFF.exists() and shutil.which("ruff") is None, reason="ruff absent")
def test_ruff_reads_every_module():
    ruff = str(RUFF) if RUFF.exists() else shutil.which("ruff")
    out = subprocess.run(
        [ruff, "check", "--show-files", "step_sim", "tests", "experiments"],
        cwd=ROOT, capture_output=True, text=True, check=True,
    ).stdout  # fmt: skip
    seen = {Path(line.strip()).resolve() for line in out.splitlines() if line.strip()}
    modules = {
        p.resolve()
        for folder in ("step_sim", "tests", "experiments")
        for p in (ROOT / folder).rglob("*.py")
        if "__pycache__" not in p.parts
    }
    assert not modules - seen, sorted(str(p.relative_to(ROOT)) for p in modules - seen)

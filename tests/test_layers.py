"""The import rules between layers (docs/design.md, "Data flow"), read from the source."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "step_sim"

# layer -> module prefixes it must never import
FORBIDDEN = {
    "packing": ("mujoco", "dm_control", "torch", "step_sim.sim", "step_sim.control"),
    "rl": ("mujoco", "dm_control", "step_sim.sim", "step_sim.control"),
    "sim": ("step_sim.packing", "step_sim.rl", "step_sim.bridge", "step_sim.episodes"),
    "control": ("step_sim.packing", "step_sim.rl", "step_sim.bridge", "step_sim.episodes"),
    "bridge": ("step_sim.commands",),
}


def imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_layer_never_imports_what_it_must_not(layer):
    bad = {
        f"{p.relative_to(ROOT)}: {m}"
        for p in (ROOT / layer).rglob("*.py")
        for m in imports(p)
        if m.startswith(FORBIDDEN[layer])
    }
    assert not bad, sorted(bad)


def test_only_the_cli_and_commands_import_the_commands():
    bad = {
        str(p.relative_to(ROOT))
        for p in ROOT.rglob("*.py")
        if p.parent.name != "commands"
        and p.name != "cli.py"
        and any(m.startswith("step_sim.commands") for m in imports(p))
    }
    assert not bad, sorted(bad)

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


EXPERIMENTS = ROOT.parent / "experiments"
PENDING = ("physics_speed.py", "physics_step_profile.py")
"""Scripts of the physics-speed work in flight (they still reach ``common`` by
``sys.path``); drop them here when that work lands."""


def _private(module: str, names: list[str]) -> bool:
    parts = module.split(".")
    return any(p.startswith("_") for p in parts) or any(n.startswith("_") for n in names)


def test_experiments_use_the_public_package_only():
    """Experiments run with the package installed: no ``sys.path`` edits, and only public
    ``step_sim`` names (their sibling modules, e.g. ``common``, are theirs)."""
    bad = set()
    for p in EXPERIMENTS.glob("*.py"):
        tree = ast.parse(p.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Attribute) and node.attr == "path":
                if isinstance(node.value, ast.Name) and node.value.id == "sys":
                    bad.add(f"{p.name}: sys.path")
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                names = [a.name for a in node.names]
                if node.module.startswith("step_sim") and _private(node.module, names):
                    bad.add(f"{p.name}: {node.module} {names}")
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name.startswith("step_sim") and _private(a.name, []):
                        bad.add(f"{p.name}: {a.name}")
    bad = {b for b in bad if not b.startswith(PENDING)}
    assert not bad, sorted(bad)


def test_the_episode_spec_never_imports_the_join():
    """The bridge builds on ``step_sim.episodes``; the spec never reaches back up."""
    assert not {m for m in imports(ROOT / "episodes.py") if m.startswith("step_sim.bridge")}

"""The import rules of the module map (docs/design.md, "Module map"), read from the source."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "step_sim"

FOUNDATION = ("errors", "files", "checks", "cartons", "bins", "stats", "seeds", "jit", "workers")
ROOT_PACKAGE = "step_sim"
"""The package root itself (``from step_sim import sim``, the gymnasium id)."""

PART_OF = {"episode_checks": "episodes", "episode_sweeps": "episodes"}
"""Top-level modules that share a group's row of the map (``episodes.py``,
``episode_checks.py``, ``episode_sweeps.py``)."""

# group -> the step_sim groups it may import (docs/design.md, "Module map")
ALLOWED = {
    **{name: FOUNDATION for name in FOUNDATION},
    "packing": (*FOUNDATION, ROOT_PACKAGE),
    "rl": (*FOUNDATION, "packing"),
    "sim": (*FOUNDATION, ROOT_PACKAGE),
    "control": (*FOUNDATION, "sim"),
    "policies": FOUNDATION,
    "episodes": (*FOUNDATION, "packing", "policies", "rl", "sim", "control"),
    "parallel": (*FOUNDATION, "distributed"),
    "bridge": (*FOUNDATION, "packing", "sim", "control", "episodes", "parallel", ROOT_PACKAGE),
    "calibrate": (
        *FOUNDATION,
        "packing",
        "sim",
        "control",
        "bridge",
        "parallel",
        ROOT_PACKAGE,
    ),  # fmt: skip
    "distributed": (*FOUNDATION, "parallel", "episodes", "rl", "bridge", "calibrate"),
}
# group -> third-party packages it must never import
NEVER = {
    "packing": ("mujoco", "dm_control", "torch", "mink", "ray"),
    "rl": ("mujoco", "dm_control", "mink", "ray"),
    "sim": ("torch", "ray"),
    "control": ("torch", "ray"),
}


def imports(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
    return out


def group(path: Path) -> str:
    rel = path.relative_to(ROOT)
    return rel.parts[0] if len(rel.parts) > 1 else PART_OF.get(rel.stem, rel.stem)


def step_sim_group(module: str) -> str | None:
    """The group a ``step_sim`` module belongs to (None: not a step_sim module)."""
    parts = module.split(".")
    if parts[0] != "step_sim":
        return None
    return PART_OF.get(parts[1], parts[1]) if len(parts) > 1 else ROOT_PACKAGE


def test_the_module_map_names_every_group():
    groups = {group(p) for p in ROOT.rglob("*.py")} - {"__init__", "cli", "commands"}
    assert groups == set(ALLOWED), sorted(groups ^ set(ALLOWED))


@pytest.mark.parametrize("name", sorted(ALLOWED))
def test_a_group_imports_only_what_the_map_allows(name):
    files = [p for p in ROOT.rglob("*.py") if group(p) == name]
    bad = set()
    for p in files:
        for m in imports(p):
            g = step_sim_group(m)
            if g is not None and g != name and g not in ALLOWED[name]:
                bad.add(f"{p.relative_to(ROOT)}: {m}")
            if m.split(".")[0] in NEVER.get(name, ()):
                bad.add(f"{p.relative_to(ROOT)}: {m}")
    assert not bad, sorted(bad)


def test_only_dist_imports_ray():
    bad = {
        str(p.relative_to(ROOT))
        for p in ROOT.rglob("*.py")
        if group(p) != "distributed" and any(m.split(".")[0] == "ray" for m in imports(p))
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
PENDING: tuple[str, ...] = ()
"""Scripts exempt from the rule while work on them is in flight (none now)."""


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

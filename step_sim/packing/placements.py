"""The registry of placement modules: every name a config, a spec or the command line
may give (``heuristic``, ``contact``, their tool-aware variants, the CEM-tuned linear
scores) and the one way to make a module from it.

A module is made only when it is asked for: the linear modules' kernels and weights are
loaded then, not when packing is imported. Objects with a ``name`` and a ``propose``
method stand for themselves (:func:`make_placement`), so the layers above packing (the
torch-based learned placement, ``step_sim.rl.learned_placement``) plug in without the
registry importing them.
"""

from __future__ import annotations

from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.placement import ContactPlacement, HeuristicPlacement, PlacementModule
from step_sim.packing.placement_tool import TOOL_AWARE

LINEAR = ("cem", "cem-fits")
"""The CEM-tuned linear afterstate scores (``placement_linear.SHIPPED_WEIGHTS``)."""


def tool_variant(name: str) -> str:
    """The tool-aware variant of the registered module ``name`` (:data:`TOOL_AWARE`), or
    ``name`` itself where it has none (it is one already, or another kind of module)."""
    return TOOL_AWARE.get(name, name)


def make_placement(name: str | PlacementModule) -> PlacementModule:
    """The registered module ``name``, or ``name`` itself if it is already a module object
    (see module docstring)."""
    if not isinstance(name, str):
        if not callable(getattr(name, "propose", None)) or not isinstance(
            getattr(name, "name", None), str
        ):
            raise ConfigError(
                f"placement {name!r} is neither a registered name ({', '.join(PLACEMENTS)}) "
                "nor an object with a str 'name' and a 'propose(bin, size)' method"
            )
        return name
    if name not in PLACEMENTS:
        raise unknown_name("placement module", name, PLACEMENTS)
    return PLACEMENTS[name]()


def _tool_aware(base: str):
    def make() -> PlacementModule:
        from step_sim.packing.placement_tool import ToolAwarePlacement

        return ToolAwarePlacement(base)

    return make


def _linear(name: str):
    def make() -> PlacementModule:
        from step_sim.packing.placement_linear import SHIPPED_WEIGHTS, LinearPlacement

        return LinearPlacement(SHIPPED_WEIGHTS[name], name=name)

    return make


PLACEMENTS = {
    "heuristic": HeuristicPlacement,
    "contact": ContactPlacement,
    **{variant: _tool_aware(base) for base, variant in TOOL_AWARE.items()},
    **{name: _linear(name) for name in LINEAR},
}
"""Registered name -> a factory of its module (no arguments)."""

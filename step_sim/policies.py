"""Registry of packing policies by name, shared by the CLI, experiments and the sim bridge.

A policy chooses an item-face index for a :class:`step_sim.packing.env.PackingEnv`::

    class Policy(Protocol):
        name: str
        def reset(self, rng: numpy.random.Generator) -> None: ...
        def act(self, env, obs: dict, preference: numpy.ndarray) -> int: ...

Entries are loaded lazily (``module:factory``) so that asking for a grid baseline never
imports torch, and asking for ``step`` never imports mujoco. Factories take keyword
arguments (``buffer_size``, ``checkpoint``, ``simulations``, ...) and ignore none silently.
"""

from __future__ import annotations

import importlib
from typing import Any

from step_sim.errors import unknown_name

POLICIES: dict[str, str] = {
    "random": "step_sim.packing.baselines:RandomPolicy",
    "top-face-space": "step_sim.packing.baselines:TopFaceSpacePolicy",
    "reorient-space": "step_sim.packing.baselines:ReorientSpacePolicy",
    "reorient-time": "step_sim.packing.baselines:ReorientTimePolicy",
    "mcts": "step_sim.packing.mcts:MCTSPolicy",
    "step": "step_sim.rl.policy:StepPolicy",
    "gopt-var1": "step_sim.rl.gopt_var1:GoptVar1Policy",
    "teacher": "step_sim.rl.teacher:TeacherPolicy",
    "lookahead": "step_sim.rl.teacher:LookaheadPolicy",
    "step-search": "step_sim.rl.search:StepSearchPolicy",
}


def policy_names() -> list[str]:
    return sorted(POLICIES)


def make_policy(name: str, **kwargs: Any):
    """Instantiate the policy registered as ``name``; unknown names list the valid ones."""
    if name not in POLICIES:
        raise unknown_name("policy", name, POLICIES)
    module_name, factory = POLICIES[name].split(":")
    return getattr(importlib.import_module(module_name), factory)(**kwargs)

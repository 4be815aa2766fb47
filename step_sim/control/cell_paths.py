"""Which implementation of each hot path a physics cell runs.

Every field switches between two implementations of the same computation, and both give
the same episode (``tests/control/test_cell_paths.py`` plays one both ways and compares
the records). :data:`LEGACY` is the code as it was before the fast paths, kept selectable
so that ``step-sim bench physics`` measures the speed-up in one run instead of quoting it.
Settings that would change the physics (timestep, solver, contact parameters) are not
here: they live in the cell's MJCF and are reported as physics changes.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class CellPaths:
    """The implementation of each hot path (True: the fast one)."""

    planning_model: bool = True
    """Planning collision checks run on a collision-only copy of the model in which boxes
    do not collide with each other (``arm_collision.PlanningModel``), and only contacts
    that can be a hit are looked at; False: the whole model's contacts, walked in Python."""
    fused_steps: bool = True
    """A trajectory is tracked by one loop over precomputed references that calls MuJoCo
    directly (``PhysicsCell.track``), the grasp monitor and the seal model inside it;
    False: one ``PhysicsCell.step`` call (servo, seal, belt, divergence check) a step."""


FAST = CellPaths()
"""The default: every fast path."""
LEGACY = CellPaths(planning_model=False, fused_steps=False)
"""Every path as before the fast cell (the bench's baseline row)."""

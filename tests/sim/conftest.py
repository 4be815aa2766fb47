"""Shared cell fixtures."""

from __future__ import annotations

import pytest

from step_sim import sim
from step_sim.sim.boxes import FACES, BoxSpec
from step_sim.sim.prefill import layered_stack


def plain(i: int, dims, cat: int = 0) -> BoxSpec:
    return BoxSpec(i, dims, dict.fromkeys(FACES, cat))


@pytest.fixture(scope="module")
def stacked_cell():
    """pack_buffer3 with 3 conveyor boxes + the 30-box layered stack in the bin, settled."""
    stack = layered_stack(seed=0)
    specs = [plain(i, (3, 3, 3)) for i in range(3)] + [s for s, _ in stack]
    env = sim.load("pack_buffer3", seed=0, specs=specs)
    env.reset()
    task, physics = env.task, env.physics
    for n, (_, pos) in enumerate(stack):
        task.place_in_bin(physics, 3 + n, pos)
    return env, stack

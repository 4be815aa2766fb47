"""The fast hot paths play the same episode as the legacy ones (CellPaths)."""

import numpy as np
import pytest

from step_sim.bridge.closed_loop import run_closed_loop
from step_sim.bridge.physics_record import without_wall_clock
from step_sim.control.cell_paths import FAST, LEGACY, CellPaths
from step_sim.episodes import EpisodeSpec


@pytest.mark.parametrize("seed", [1])
def test_legacy_and_fast_paths_give_the_same_record(seed):
    spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", seed=seed, max_items=3)
    fast = run_closed_loop(spec.build(), paths=FAST).record
    legacy = run_closed_loop(spec.build(), paths=LEGACY).record
    assert len(fast["sim"]["actions"]) == 3
    assert without_wall_clock(fast) == without_wall_clock(legacy)
    # the comparison itself sees a difference of one measured second
    other = {**legacy, "sim": {**legacy["sim"], "sim_s": legacy["sim"]["sim_s"] + 1}}
    assert without_wall_clock(fast) != without_wall_clock(other)


def test_each_path_switch_alone_keeps_the_physics_state():
    """Each switch on its own: the same joint and box state after a short episode."""
    spec = EpisodeSpec(policy="top-face-space", task="pack_buffer3", seed=2, max_items=1)
    states = []
    for paths in (LEGACY, CellPaths(planning_model=True, fused_steps=False),
                  CellPaths(planning_model=False, fused_steps=True)):  # fmt: skip
        res = run_closed_loop(spec.build(), paths=paths)
        d = res.cell_env.physics.data
        states.append((float(d.time), np.array(d.qpos), np.array(d.qvel)))
    for t, q, v in states[1:]:
        assert t == states[0][0]
        np.testing.assert_array_equal(q, states[0][1])
        np.testing.assert_array_equal(v, states[0][2])

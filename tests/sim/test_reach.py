"""Every bin cell and every conveyor slot is reachable with a downward tool."""

from __future__ import annotations

import numpy as np

from step_sim.sim import kinematics as kin
from step_sim.sim.gripper import tool_transform
from step_sim.sim.layout import DEFAULT_LAYOUT, MAX_SLOTS
from step_sim.sim.reach import bin_targets, sweep_bin, sweep_slots


def test_every_bin_cell_reachable_tool_down() -> None:
    fails, sols = sweep_bin(DEFAULT_LAYOUT)
    assert len(sols) == 10 * 10 * 10
    assert fails == []
    base = np.array([0, 0, DEFAULT_LAYOUT.base_height])
    targets = bin_targets(DEFAULT_LAYOUT)
    for key in [(0, 0, 0), (9, 9, 0), (9, 0, 9), (0, 9, 9), (5, 7, 4)]:
        q = sols[key]
        assert np.all(q >= kin.JOINT_RANGES[:, 0]) and np.all(q <= kin.JOINT_RANGES[:, 1])
        t = kin.fk(q, tool_transform())
        assert np.linalg.norm(t[:3, 3] + base - targets[key]) < 1e-3
        assert t[2, 2] < -0.999  # tool axis straight down


def test_every_conveyor_slot_reachable_tool_down() -> None:
    assert sweep_slots(DEFAULT_LAYOUT, MAX_SLOTS) == []


def test_far_point_is_not_reachable() -> None:
    # the sweep can fail: a point 2.5 m out is beyond the 1.65 m reach
    from step_sim.sim.reach import solve_down

    assert not solve_down(np.array([2.5, 0.0, 0.3]), DEFAULT_LAYOUT)[1]

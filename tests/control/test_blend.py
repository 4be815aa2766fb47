"""Blended time-optimal parametrization (control/blend.py) on the IRB 2600's kinematics."""

import numpy as np
import pytest

from step_sim.control.blend import blended_parametrize
from step_sim.control.trajectory import IRB2600_AMAX, IRB2600_VMAX, time_parametrize
from step_sim.sim import kinematics as kin
from step_sim.sim.gripper import tool_transform

TOOL = tool_transform()


def fk(q):
    return kin.fk(q, TOOL)[:3, 3]


def carry_waypoints():
    q0 = np.array([3.0, 0.2, 0.3, 0.0, 1.0, 0.0])
    lift = np.array([q0 + [0, -0.02 * k, -0.02 * k, 0, 0.04 * k, 0] for k in range(1, 4)])
    swing = np.array([lift[-1] + [-0.35 * k, 0.01 * k, 0, 0, 0, 0.3 * k] for k in range(1, 9)])
    return [q0, lift, swing]


@pytest.mark.parametrize("a_tool, v_tool, scale", [(30.0, 2.5, 1.0), (1.9, 0.6, 0.4)])
def test_blended_is_faster_than_rest_to_rest_and_keeps_every_bound(a_tool, v_tool, scale):
    wps = carry_waypoints()
    kw = {"a_tool": a_tool, "v_tool": v_tool, "fk": fk, "joint_scale": scale}
    blended = blended_parametrize(wps, IRB2600_VMAX, IRB2600_AMAX, labels=["lift", "go"], **kw)
    rest = time_parametrize(wps, IRB2600_VMAX, IRB2600_AMAX, labels=["lift", "go"], **kw)
    assert blended is not None
    assert blended.duration < rest.duration
    t = np.linspace(0.0, blended.duration, 1501)
    q, qd, qdd = blended.sample(t)
    np.testing.assert_allclose(q[0], wps[0], atol=1e-9)
    np.testing.assert_allclose(q[-1], wps[-1][-1], atol=1e-9)
    assert np.abs(qd[0]).max() < 1e-6 and np.abs(qd[-1]).max() < 1e-6  # rest at the ends
    assert np.all(np.abs(qd) <= IRB2600_VMAX * scale * 1.01)
    assert np.all(np.abs(qdd[1:-1]) <= IRB2600_AMAX * scale * 1.01)
    p = np.array([fk(x) for x in q])
    dt = t[1] - t[0]
    v = np.gradient(p, dt, axis=0)
    acc = np.gradient(v, dt, axis=0)
    assert np.linalg.norm(v, axis=1).max() <= v_tool * 1.02
    assert np.linalg.norm(acc[3:-3], axis=1).max() <= a_tool * 1.05
    # the labelled pieces add up and the lift comes first
    assert blended.segment_time("lift") + blended.segment_time("go") == pytest.approx(
        blended.duration
    )
    assert 0 < blended.segment_time("lift") < blended.segment_time("go")

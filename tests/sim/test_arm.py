"""Servo tracking of a time-parametrized joint trajectory and holding a payload."""

from __future__ import annotations

import numpy as np

from step_sim import sim
from step_sim.sim.boxes import FACES, BoxSpec


def _cell():
    env = sim.load("pack_buffer1", specs=[BoxSpec(0, (2, 2, 2), dict.fromkeys(FACES, 0))])
    env.reset()
    return env  # keep the Environment alive: physics handles are weak references


def test_quintic_move_at_90pct_speed_tracks_within_half_a_degree() -> None:
    env = _cell()
    task, physics = env.task, env.physics
    arm = task.arm
    q0 = arm.home_qpos.copy()
    q1 = q0 + np.array([2.0, 0.6, -0.5, 1.5, -0.8, 2.0])
    # quintic peak speed is 1.875 dq / T; the slowest joint sets T at 90 % of its limit
    T = float(np.max(1.875 * np.abs(q1 - q0) / (0.9 * arm.velocity_limits)))
    pos, vel = physics.bind(arm.actuators), physics.bind(arm.velocity_actuators)
    dt = physics.model.opt.timestep
    worst = np.zeros(6)
    for i in range(int((T + 0.5) / dt)):
        s = min(i * dt / T, 1.0)
        q_ref = q0 + (q1 - q0) * (10 * s**3 - 15 * s**4 + 6 * s**5)
        pos.ctrl = q_ref
        vel.ctrl = (q1 - q0) * (30 * s**2 - 60 * s**3 + 30 * s**4) / T
        task.step(physics, 1)
        worst = np.maximum(worst, np.abs(arm.joint_positions(physics) - q_ref))
    assert np.rad2deg(worst).max() < 0.5, np.rad2deg(worst)
    np.testing.assert_allclose(arm.joint_positions(physics), q1, atol=np.deg2rad(0.05))
    assert np.all(np.abs(arm.joint_velocities(physics)) < 0.05)


def test_without_gains_the_arm_would_sag() -> None:
    # the position servos carry real gains (a default-class clash once left kp = 1)
    env = _cell()
    task, physics = env.task, env.physics
    kp = physics.model.actuator_gainprm[physics.bind(task.arm.actuators).element_id, 0]
    assert np.all(kp >= 1000)
    # and with them the home pose holds: the tool stays within 0.5 mm over 1 s
    site = physics.bind(task.gripper.tool_site)
    start = site.xpos.copy()
    task.step(physics, 500)
    assert np.linalg.norm(site.xpos - start) < 5e-4

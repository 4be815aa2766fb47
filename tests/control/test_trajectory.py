import numpy as np
import pytest

from step_sim.control.speed import SPEED_LADDER, slower, speed_level
from step_sim.control.trajectory import (
    IRB2600_AMAX,
    IRB2600_VMAX,
    override_schedule,
    time_parametrize,
)
from step_sim.errors import ConfigError


def planar_fk(q):
    """Toy 3-link planar arm (0.7, 0.8, 0.1 m) standing in for the tool position."""
    a = np.cumsum(q[:3])
    x = 0.7 * np.cos(a[0]) + 0.8 * np.cos(a[1]) + 0.1 * np.cos(a[2])
    y = 0.7 * np.sin(a[0]) + 0.8 * np.sin(a[1]) + 0.1 * np.sin(a[2])
    return np.array([x, y, 0.01 * q[3]])


def random_waypoints(rng, n=5):
    return [rng.uniform(-2.0, 2.0, 6) for _ in range(n)]


@pytest.mark.parametrize("seed", range(5))
def test_sampled_joint_velocity_and_acceleration_within_limits(seed):
    rng = np.random.default_rng(seed)
    wps = random_waypoints(rng)
    traj = time_parametrize(wps)
    t = np.linspace(0, traj.duration, 4001)
    q, qd, qdd = traj.sample(t)
    assert np.all(np.abs(qd) <= IRB2600_VMAX * (1 + 1e-9))
    assert np.all(np.abs(qdd) <= IRB2600_AMAX * (1 + 1e-9))
    # at least one joint saturates a limit somewhere (the profile is not lazily slow)
    assert np.max(np.abs(qd) / IRB2600_VMAX) > 0.99 or np.max(np.abs(qdd) / IRB2600_AMAX) > 0.99
    # passes through every waypoint, at rest
    for k, t_k in enumerate(traj.starts):
        qk, qdk, _ = traj.sample(float(t_k))
        np.testing.assert_allclose(qk, wps[k], atol=1e-9)
        np.testing.assert_allclose(qdk, 0.0, atol=1e-9)


@pytest.mark.parametrize("level", [0, 2, 4])
def test_tool_acceleration_and_speed_within_speed_level(level):
    lv = speed_level(level)
    rng = np.random.default_rng(level)
    wps = random_waypoints(rng, 4)
    traj = time_parametrize(wps, a_tool=lv.a_tool, v_tool=lv.v_tool, fk=planar_fk)
    dt = 1e-3
    t = np.arange(0, traj.duration, dt)
    q, _, _ = traj.sample(t)
    p = np.array([planar_fk(x) for x in q])
    v = np.gradient(p, dt, axis=0)
    a = np.gradient(v, dt, axis=0)
    # finite differences smear the ramp steps of s''; interior samples only
    assert np.linalg.norm(v, axis=1).max() <= lv.v_tool * 1.02
    inner = np.ones(len(t), bool)
    ramp_edges = np.concatenate(
        [
            [s0, s0 + g.t_ramp, s0 + g.duration - g.t_ramp]
            for s0, g in zip(traj.starts, traj.segments, strict=False)
        ]
    )
    for e in ramp_edges:
        inner &= np.abs(t - e) > 3 * dt
    assert np.linalg.norm(a[inner], axis=1).max() <= lv.a_tool * 1.02


def test_slower_level_takes_longer():
    rng = np.random.default_rng(7)
    wps = random_waypoints(rng, 3)
    durations = [
        time_parametrize(
            wps, a_tool=lv.a_tool, v_tool=lv.v_tool, fk=planar_fk, joint_scale=lv.joint_scale
        ).duration
        for lv in SPEED_LADDER
    ]
    assert all(b > a for a, b in zip(durations, durations[1:], strict=False))


def test_labels_and_errors():
    wps = [np.zeros(6), np.ones(6) * 0.5, np.ones(6)]
    traj = time_parametrize(wps, labels=["lift", "transport"])
    assert traj.segment_time("lift") + traj.segment_time("transport") == pytest.approx(
        traj.duration
    )
    with pytest.raises(ConfigError):
        time_parametrize(wps[:1])
    with pytest.raises(ConfigError, match="fk"):
        time_parametrize(wps, a_tool=1.0)
    with pytest.raises(ConfigError, match="allowed"):
        speed_level(len(SPEED_LADDER))
    assert slower(SPEED_LADDER[-1]) is None
    assert slower(SPEED_LADDER[0]) is SPEED_LADDER[1]


@pytest.mark.parametrize("seed", range(3))
def test_via_points_smooth_and_within_limits(seed):
    rng = np.random.default_rng(100 + seed)
    start = rng.uniform(-1, 1, 6)
    vias = start + np.cumsum(rng.uniform(-0.4, 0.4, (4, 6)), axis=0)
    lv = speed_level(1)
    traj = time_parametrize(
        [start, vias], a_tool=lv.a_tool, v_tool=lv.v_tool, fk=planar_fk, labels=["move"]
    )
    t = np.linspace(0, traj.duration, 6001)
    q, qd, qdd = traj.sample(t)
    assert np.all(np.abs(qd) <= IRB2600_VMAX * 1.001)
    assert np.all(np.abs(qdd) <= IRB2600_AMAX * 1.001)
    np.testing.assert_allclose(q[-1], vias[-1], atol=1e-9)
    # passes every via point, without stopping there
    for v in vias[:-1]:
        k = np.argmin(np.linalg.norm(q - v, axis=1))
        assert np.linalg.norm(q[k] - v) < 2e-3
        assert np.linalg.norm(qd[k]) > 1e-2


def test_override_schedule_ramps_down_and_matches_step_by_step_sampling():
    traj = time_parametrize([np.zeros(6), np.full(6, 0.8), np.array([0.2, 0.5, 0.1, 0, 0, 1])])
    dt, tau0 = 0.002, 0.3 * traj.duration
    rates, taus, q, qd = override_schedule(traj, tau0, 1.0, dt, 0.4, 0.3)
    assert rates[0] == pytest.approx(1.0 - dt * 0.6 / 0.3) and min(rates) == 0.4
    assert np.all(np.diff(rates) <= 0) and np.all(np.diff(taus) > 0)
    assert taus[-1] == traj.duration and taus[-2] < traj.duration - 1e-12
    # 150 steps to come down to 40 %, then 40 % of real time for the rest
    assert rates[149] == pytest.approx(0.4) and rates[148] > 0.4
    for j in (0, 77, len(taus) - 1):
        q1, qd1, _ = traj.sample(taus[j])
        np.testing.assert_array_equal(q[j], q1)
        np.testing.assert_array_equal(qd[j], qd1)

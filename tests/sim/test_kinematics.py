"""The IRB 2600 MJCF against the datasheet and an independent numpy chain."""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np
import pytest

from step_sim.sim import kinematics as kin

ASSETS = Path(__file__).resolve().parents[2] / "assets" / "irb2600"


@pytest.fixture(scope="module")
def model() -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_path(str(ASSETS / "scene.xml"))


def test_fk_matches_numpy_chain(model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    site = model.site("attachment_site").id
    rng = np.random.default_rng(0)
    for _ in range(300):
        q = rng.uniform(kin.JOINT_RANGES[:, 0], kin.JOINT_RANGES[:, 1])
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        t = kin.fk(q)
        assert np.linalg.norm(t[:3, 3] - data.site_xpos[site]) < 1e-4  # 0.1 mm
        assert np.abs(t[:3, :3] - data.site_xmat[site].reshape(3, 3)).max() < 1e-6


def test_zero_pose_matches_datasheet_offsets() -> None:
    t = kin.fk(np.zeros(6))
    # flange at a1 + d4 + d6 forward, d1 + a2 + a3 up, facing +x
    np.testing.assert_allclose(t[:3, 3], [0.150 + 0.795 + 0.085, 0, 0.445 + 0.700 + 0.115])
    np.testing.assert_allclose(t[:3, 2], [1, 0, 0], atol=1e-12)


def test_ranges_and_velocity_limits_match_datasheet(model: mujoco.MjModel) -> None:
    datasheet_range = [(-180, 180), (-95, 155), (-180, 75), (-400, 400), (-120, 120), (-400, 400)]
    datasheet_speed = [175, 175, 175, 360, 360, 500]
    for i, name in enumerate(kin.JOINT_NAMES):
        jnt = model.joint(name)
        np.testing.assert_allclose(np.rad2deg(jnt.range), datasheet_range[i], atol=1e-5)
        act = model.actuator(f"joint{i + 1}")
        np.testing.assert_allclose(act.ctrlrange, jnt.range)
    vel = model.numeric("irb2600_velocity_limits").data
    np.testing.assert_allclose(np.rad2deg(vel), datasheet_speed, atol=1e-5)
    np.testing.assert_allclose(kin.VELOCITY_LIMITS_DEG, datasheet_speed)


def test_home_keyframe_within_limits_and_tool_down(model: mujoco.MjModel) -> None:
    key = model.key("home")
    rng = model.jnt_range
    assert np.all(key.qpos >= rng[:, 0]) and np.all(key.qpos <= rng[:, 1])
    np.testing.assert_allclose(key.ctrl[:6], key.qpos)
    np.testing.assert_allclose(key.ctrl[6:], 0)
    assert kin.fk(key.qpos)[2, 2] == pytest.approx(-1.0)  # flange +z points down


def test_holds_home_without_warnings(model: mujoco.MjModel) -> None:
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    mujoco.mj_step(model, data, nstep=500)
    assert all(w.number == 0 for w in data.warning)
    np.testing.assert_allclose(data.qpos, model.key("home").qpos, atol=1e-4)
    assert model.body_subtreemass[model.body("base_link").id] == pytest.approx(272.0)


def test_ik_roundtrip() -> None:
    rng = np.random.default_rng(1)
    for _ in range(10):
        q = rng.uniform(-0.8, 0.8, 6)
        q[4] = rng.uniform(0.5, 1.5)  # away from the wrist singularity
        q_sol, ok = kin.solve_ik(kin.fk(q), np.zeros(6) + [0, 0, 0, 0, 1.0, 0])
        assert ok
        assert np.linalg.norm(kin.fk(q_sol)[:3, 3] - kin.fk(q)[:3, 3]) < 1e-3

import json

import numpy as np
import pytest

from step_sim.control.cost_table import SCHEMA, build_table, write_table
from step_sim.control.measure import GraspMonitor, MeasuredAction, tilt_angle
from step_sim.errors import RecordError

I3 = np.eye(3)


def rot_x(deg):
    a = np.deg2rad(deg)
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def test_monitor_quiet_while_box_follows_tool():
    mon = GraspMonitor()
    mon.start([0, 0, 1], I3, [0, 0, 0.9], I3)
    for k in range(50):
        p = np.array([0.01 * k, 0, 1])
        assert mon.update(p, I3, p - [0, 0, 0.1], I3, 6, [1, 0, 0], [1, 0, 0]) is None


@pytest.mark.parametrize(
    "box_offset, cups, v_box, word",
    [
        ([0.07, 0, 0], 6, [0, 0, 0], "mm"),
        ([0, 0, 0], 0, [0, 0, 0], "cups"),
        ([0, 0, 0], 6, [0, 0, -0.6], "lags"),
    ],
)
def test_monitor_flags_each_symptom_after_patience(box_offset, cups, v_box, word):
    mon = GraspMonitor()
    mon.start([0, 0, 1], I3, [0, 0, 0.9], I3)
    reasons = [
        mon.update([0, 0, 1], I3, np.array([0, 0, 0.9]) + box_offset, I3, cups, [0, 0, 0], v_box)
        for _ in range(mon.th.patience)
    ]
    assert reasons[:-1] == [None] * (mon.th.patience - 1)
    assert word in reasons[-1]


def test_monitor_flags_rotation_slip_and_tilt():
    mon = GraspMonitor()
    mon.start([0, 0, 1], I3, [0, 0, 0.9], I3)
    out = [
        mon.update([0, 0, 1], I3, [0, 0, 0.9], rot_x(25), 6, [0, 0, 0], [0, 0, 0])
        for _ in range(mon.th.patience)
    ]
    assert "deg" in out[-1]
    assert tilt_angle(I3, rot_x(30)) == pytest.approx(30.0)


def test_a_rocking_box_still_sealed_slows_the_move_but_is_not_lost():
    mon = GraspMonitor()
    mon.start([0, 0, 1], I3, [0, 0, 0.9], I3)
    out = [
        mon.update([0, 0, 1], I3, [0, 0, 0.9], rot_x(8), 6, [0, 0, 0], [0, 0, 0])
        for _ in range(3 * mon.th.patience)
    ]
    assert out == [None] * len(out)
    assert mon.onset


def test_measured_action_record_keys():
    rec = MeasuredAction(item=3, total_s=4.123456, retries=1).to_record()
    assert set(rec) == {
        "item",
        "reorient_s",
        "transport_s",
        "retry_s",
        "retries",
        "total_s",
        "settle_mm",
        "tilt_deg",
        "level",
        "safety_factor",
        "a_tool",
        "slowed",
        "outcome",
        "reason",
        "released",
        "attempts",
        "status",
    }
    assert rec["total_s"] == 4.1235


def fake_trials():
    out = []
    for face in ("top", "front", "back", "left", "right"):
        for cat in (0, 1, 2):
            for level in (0, 1):
                for k in range(4):
                    fail = level == 0 and cat > 0
                    out.append(
                        {
                            "face": face,
                            "category": cat,
                            "level": level,
                            "placed": True,
                            "retries": int(fail),
                            "total_s": 3.0 + level + 5.0 * fail + 0.1 * k,
                        }
                    )
    return out


def test_cost_table_picks_fastest_level_with_retries(tmp_path):
    table = build_table(fake_trials(), {"seed": 0})
    assert table["schema"] == SCHEMA
    assert table["faces"]["top"]["0"]["speed_level"] == 0.0
    assert table["faces"]["top"]["2"]["speed_level"] == 1.0  # level 0 retries cost more
    assert table["faces"]["top"]["2"]["fail_rate"] == 0.0
    assert table["faces"]["top"]["2"]["levels"]["0"]["fail_rate"] == 1.0
    assert table["scale"] == max(e["mean"] for c in table["faces"].values() for e in c.values())
    path = write_table(tmp_path / "c.json", table)
    assert json.loads(path.read_text())["faces"]["back"]["1"]["n"] == 4
    with pytest.raises(RecordError, match="no trials"):
        build_table([t for t in fake_trials() if t["face"] != "back"], {})


def test_the_compiled_slip_turn_and_lag_match_the_pose_functions():
    from scipy.spatial.transform import Rotation

    from step_sim.control._monitor_kernel import rigid_velocity, slip_turn_lag
    from step_sim.control.measure import relative_pose, rotation_angle

    rng = np.random.default_rng(4)
    for k in range(20):
        R_t, R_b, ref_R = (Rotation.random(random_state=10 * k + i).as_matrix() for i in range(3))
        p_t, p_b, ref_p, v_r, v_b, w_t = rng.normal(size=(6, 3))
        slip, turn, lag = slip_turn_lag(p_t, R_t, p_b, R_b, ref_p, ref_R, v_r, v_b)
        p_rel, R_rel = relative_pose(p_t, R_t, p_b, R_b)
        assert slip == pytest.approx(np.linalg.norm(p_rel - ref_p), abs=1e-12)
        assert turn == pytest.approx(rotation_angle(ref_R.T @ R_rel), abs=1e-7)
        assert lag == pytest.approx(np.linalg.norm(v_b - v_r), abs=1e-12)
        assert np.allclose(rigid_velocity(v_r, w_t, p_t, p_b), v_r + np.cross(w_t, p_b - p_t))

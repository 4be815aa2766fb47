"""Episode metrics and the physics row count typed outcomes, from records alone."""

import pytest

from step_sim.bridge.metrics import (
    ACTION_COLUMNS,
    action_rows,
    box_fates,
    decision_header,
    decision_text,
    episode_metrics,
    physics_row,
    row_header,
    row_text,
)


def _action(item, outcome, total_s, retries=0, **kw):
    return {
        "item": item,
        "reorient_s": 0.0,
        "transport_s": total_s,
        "retry_s": 0.0,
        "retries": retries,
        "total_s": total_s,
        "settle_mm": 5.0,
        "tilt_deg": 1.0,
        "outcome": outcome,
        "reason": "" if outcome == "placed" else "why",
        "released": outcome in ("placed", "off_target", "tipped"),
        "attempts": [],
        "face": "top",
        "surface": 0,
        "mass_kg": 1.0,
        "level": 1,
        "planned_s": 2.0,
    } | kw


def _record(episode, actions, util, stopped=None):
    n = max((a["item"] for a in actions), default=-1) + 1
    return {
        "policy": "p",
        "seed_root": 0,
        "utilization": util,
        "buffer_size": 3,
        "items": [{"id": i, "dims": [1, 1, 1]} for i in range(n)],
        "sim": {
            "task": "pack_buffer3",
            "episode": episode,
            "actions": actions,
            "faces": {"top": len(actions)},
            "stopped": stopped,
            "wall_s": 1.0,
            "sim_s": 2.0,
        },
    }


RECORDS = [
    _record(0, [_action(0, "placed", 4.0), _action(1, "outside", 6.0, retries=2)], 0.5),
    _record(1, [_action(0, "placed", 3.0), _action(1, "tipped", 5.0)], 0.3, stopped="limit"),
]


def test_physics_row_counts_outcomes_with_intervals():
    row = physics_row(RECORDS)
    assert row["episodes"] == 2 and row["actions"] == 4
    assert row["on_target_pct"]["value"] == 50.0 and row["on_target_pct"]["n"] == 4
    assert row["lost_pct"]["value"] == 25.0 and row["tipped_pct"]["value"] == 25.0
    assert row["on_target_pct"]["lo"] < 50.0 < row["on_target_pct"]["hi"]
    assert row["util_on_target_pct"]["value"] == pytest.approx(40.0)
    assert row["measured_s"]["value"] == pytest.approx(4.5)
    # seconds per item on target: episode 0 spent 10 s for 1 box, episode 1 8 s for 1
    assert row["s_per_item"]["value"] == pytest.approx(9.0)
    assert row["retries_per_action"]["value"] == pytest.approx(0.5)
    assert row["outcomes"]["placed"] == 2 and row["outcomes"]["no_path"] == 0
    assert row["stopped_episodes"] == 1
    line = row_text("p", row)
    assert line.split()[0] == "p" and "50.0 [" in line
    # the columns line up under the header, also for a label longer than the default
    head, long = row_header(40), row_text("x" * 40, row, 40)
    assert head.index("eps") + 3 == long.index(" 2 ") + 2


def test_episode_metrics_and_csv_rows():
    m = episode_metrics(RECORDS[0])
    assert m["on_target"] == 1 and m["outcomes"]["outside"] == 1
    assert m["s_per_item_on_target"] == 10.0 and m["retries"] == 2
    rows = action_rows(RECORDS[1])
    assert [r["outcome"] for r in rows] == ["placed", "tipped"]
    assert all(tuple(r) == ACTION_COLUMNS for r in rows) and rows[0]["episode"] == 1


def test_records_from_before_the_enum_are_read_from_their_status():
    legacy = _action(0, "placed", 4.0)
    for key in ("outcome", "reason", "released", "attempts"):
        legacy.pop(key)
    legacy["status"] = "failed: suction lost (slip 70 mm) at level 0"
    row = physics_row([_record(0, [legacy], 0.0)])
    assert row["outcomes"]["suction_lost"] == 1 and row["on_target_pct"]["value"] == 0.0


def test_knocked_boxes_leave_the_utilization_and_pushed_out_ones_count_as_lost():
    rec = _record(0, [_action(0, "placed", 4.0), _action(1, "placed", 3.0)], 0.012)
    rec |= {"bin_size": [10, 10, 10], "items": [{"id": 0, "dims": [2, 2, 2]},
            {"id": 1, "dims": [1, 2, 2]}], "placements": [{"item": 0}, {"item": 1}]}  # fmt: skip
    rec["sim"] |= {"disturbed": [0], "moved_outside": [0]}
    m = episode_metrics(rec)
    assert m["utilization_pct"] == 1.2 and m["util_on_target_pct"] == pytest.approx(0.4)
    assert m["lost_boxes"] == 1
    assert physics_row([rec])["lost_pct"]["value"] == 50.0


def test_every_decision_counts_refusals_by_cause_and_the_reject_lane():
    rec = _record(0, [_action(0, "placed", 4.0), _action(1, "placed", 3.0)], 0.5)
    rec["sim"] |= {
        "rejected": [{"item": 2, "face": "front", "outcome": "weak_grip"},
                     {"item": 2, "face": "left", "outcome": "collision"},
                     {"item": 3, "face": "top", "outcome": "weak_grip"}],
        "diverted": [2], "filtered": [5, 6], "disturbed": [0], "cell_m": 0.08,
    }  # fmt: skip
    rec |= {"bin_size": [10, 10, 10], "items": [{"id": 0, "dims": [5, 10, 10]},
            *({"id": i, "dims": [1, 1, 1]} for i in range(1, 7))],
            "placements": [{"item": 0}, {"item": 1}]}  # fmt: skip
    rec["sim"]["disturbed"] = [1]  # the small one: 0.1 points off the grid's 50 %
    m = episode_metrics(rec)
    assert m["decisions"] == {"decisions": 5, "placed": 2, "diverted": 1, "filtered": 2,
                              "knocked_off": 1,
                              "refused": {"collision": 1, "weak_grip": 2}}  # fmt: skip
    # the 10^3 grid of 8 cm cells is 0.512 m^3 of the 0.92 x 1.12 x 0.80 m bin (62.1 %)
    assert m["util_of_bin_pct"] == pytest.approx(49.9 * 0.512 / (0.92 * 1.12 * 0.80), abs=0.01)
    row = physics_row([rec, RECORDS[0]])
    assert row["decisions"] == 7
    assert row["placed_per_decision_pct"]["value"] == pytest.approx(300 / 7, abs=0.01)
    assert row["refused_per_decision_pct"]["value"] == pytest.approx(300 / 7, abs=0.01)
    assert row["refused_by_cause"] == {"collision": 1, "weak_grip": 2}
    assert row["filtered"] == 2 and row["knocked_off_pct"]["value"] == pytest.approx(
        100 / 3, abs=0.01
    )
    assert row["cycle_s_per_placed"]["value"] == pytest.approx((1.0 + 2.0) / 2)  # sim_s 2 / placed


def _fates_record():
    acts = [_action(0, "placed", 4.0), _action(1, "placed", 3.0), _action(2, "tipped", 2.0),
            _action(3, "suction_lost", 5.0), _action(4, "outside", 1.0),
            _action(5, "placed", 2.0)]  # fmt: skip
    rec = _record(0, acts, 0.3)
    rec |= {"buffer_size": 3, "bin_size": [10, 10, 10],
            "items": [{"id": i, "dims": [1, 1, 1]} for i in range(11)],
            "placements": [{"item": 0}, {"item": 1}, {"item": 5}]}  # fmt: skip
    rec["sim"] |= {"diverted": [6], "filtered": [7], "disturbed": [1, 5], "moved_outside": [5]}
    return rec


def test_every_box_that_entered_the_cell_has_one_fate_and_they_add_up():
    f = box_fates(_fates_record())
    assert f == {"entered": 11, "on_target": 1, "knocked_off": 1, "off_target": 1,
                 "dropped_in_bin": 1, "outside": 2, "diverted": 1, "filtered": 1,
                 "on_belt": 3, "tipped": 1}  # fmt: skip
    row = physics_row([_fates_record()])
    assert row["boxes"]["entered"] == 11 and row["outside_pct"]["value"] == pytest.approx(
        200 / 11, abs=0.01
    )
    assert row["lane_pct"]["value"] == pytest.approx(200 / 11, abs=0.01)
    text = decision_text("p", row)
    assert "11 entered = 1 on target + 1 knocked off" in text and "3 on belt (1 tipped)" in text
    assert decision_header().split()[:2] == ["row", "decisions"]


@pytest.mark.parametrize(
    ("edit", "says"),
    [
        (lambda r: r["sim"]["diverted"].append(0), "both on_target and diverted"),
        (lambda r: r["sim"]["filtered"].append(42), "never entered"),
        (lambda r: r["items"].append({"id": 11, "dims": [1, 1, 1]}), "more than the belt"),
    ],
)
def test_a_box_in_two_fates_or_unaccounted_for_is_an_error(edit, says):
    from step_sim.errors import RecordError

    rec = _fates_record()
    edit(rec)
    with pytest.raises(RecordError, match=says):
        box_fates(rec)

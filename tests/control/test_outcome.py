import json
import re
from pathlib import Path

import pytest

from step_sim.control.measure import MeasuredAction
from step_sim.control.outcome import Outcome, legacy_outcome, parse_outcome, status_text
from step_sim.errors import RecordError, UnknownNameError


@pytest.mark.parametrize("outcome", list(Outcome))
def test_record_round_trip_through_json(outcome):
    m = MeasuredAction(
        item=4,
        total_s=5.25,
        retries=2,
        outcome=outcome,
        reason="" if outcome is Outcome.PLACED else f"why {outcome.value}",
        attempts=[Outcome.SUCTION_LOST, Outcome.NO_SEAL],
    )
    rec = json.loads(json.dumps(m.to_record()))
    assert rec["outcome"] == outcome.value
    back = MeasuredAction.from_record(rec)
    assert back == m
    assert back.to_record() == rec


def test_status_is_derived_from_outcome_and_release():
    assert MeasuredAction(item=1).status == "placed"
    tipped = MeasuredAction(item=1, outcome=Outcome.TIPPED, reason="tipped 20 deg")
    assert tipped.status == "placed: tipped 20 deg" and tipped.released
    lost = MeasuredAction(item=1, outcome="suction_lost", reason="suction lost (slip)")
    assert lost.status == "failed: suction lost (slip)" and not lost.released
    # the join marks a released box that fell out of the bin: it stays "placed: ..."
    tipped.outcome = Outcome.OUTSIDE
    tipped.note("(outside the bin: removed from the cell)")
    assert tipped.status == "placed: tipped 20 deg (outside the bin: removed from the cell)"
    assert status_text(Outcome.OUTSIDE, "", released=False) == "failed: outside"


def test_old_records_read_through_their_status():
    old = {"item": 2, "total_s": 3.0, "status": "failed: no cup sealed on the face"}
    m = MeasuredAction.from_record(old)
    assert m.outcome is Outcome.NO_SEAL and not m.released
    assert m.status == old["status"]
    assert MeasuredAction.from_record({"item": 1, "status": "placed"}).outcome.on_target


PLAN = "grasp: IK: 3 mm / 0 deg off at [-1.08, -0.03, 0.74]"
COLLISION = "carry: arm collision at [0.05, -0.75, 0.59] (irb2600/suction_gripper/cup2_lip / bin)"


@pytest.mark.parametrize(
    ("status", "outcome"),
    [
        ("placed", "placed"),
        ("placed: tipped 20 deg", "tipped"),
        ("placed: off target by 80 mm (in the bin: obstacle (1, 2, 0)..(3, 4, 2))", "off_target"),
        ("placed: tipped 31 deg (outside the bin: removed from the cell)", "outside"),
        ("failed: no cup sealed while staging (in the bin, outside the grid)", "no_seal"),
        ("failed: suction lost (slip 61 mm) while staging (box removed from the cell)",
         "suction_lost"),
        ("failed: suction lost (0 cups in contact) at level 4", "suction_lost"),
        ("failed: no path from the grasp to the bin", "no_path"),
        ("failed: face back not graspable and no staging turn works", "not_graspable"),
        (f"failed: face left not graspable, even after staging ({PLAN})", "not_graspable"),
        ("failed: face top not graspable here and no staging turn makes it graspable "
         f"(staging: {COLLISION}) (direct plan: carry: branch jump 1.25 rad at [1.0, 0.1, 0.7])",
         "not_graspable"),
        # of the last and the first failure, the one whose format comes first decides
        ("failed: no path from the grasp to the bin (first failure: suction lost (slip 6 deg) "
         "at level 2)", "suction_lost"),
        ("failed: no cup sealed on the face (first failure: suction lost (box lags tool by "
         "0.31 m/s) at level 4) (outside the bin: removed from the cell)", "outside"),
    ],
)  # fmt: skip
def test_each_legacy_format_reads_to_its_outcome(status, outcome):
    assert legacy_outcome(status) is Outcome(outcome)


def test_every_stored_legacy_status_reads_as_it_always_has():
    """The statuses without an outcome that the repository ever stored (its history: the
    calibration trials before the outcome existed) read to the outcomes they always did."""
    path = Path(__file__).resolve().parents[1] / "fixtures" / "legacy_statuses.json"
    stored = json.loads(path.read_text())["statuses"]
    assert len(stored) == 81
    assert {s: legacy_outcome(s).value for s in stored} == stored


@pytest.mark.parametrize(
    "status",
    [
        "failed: face top not graspable (x) (outside the bin: r)",  # no such format
        "failed: grasp: no cup placement holds the 4.2 kg box by face top",  # written with
        "placed: outside",  # an outcome only
        "placed (outside the bin: removed from the cell)",
        "dropped",
    ],
)
def test_a_status_of_no_legacy_format_is_refused_naming_it(status):
    with pytest.raises(RecordError, match=re.escape(repr(status))):
        legacy_outcome(status)
    with pytest.raises(RecordError, match="no 'outcome'"):
        MeasuredAction.from_record({"item": 1, "status": status})


def test_bad_names_are_refused():
    with pytest.raises(UnknownNameError, match="placed"):
        parse_outcome("dropped")
    with pytest.raises(RecordError, match="item"):
        MeasuredAction.from_record({"status": "placed"})


def test_an_attempt_is_typed_by_its_outcome():
    from step_sim.control.outcome import Attempt

    ok = Attempt(Outcome.PLACED, transport_s=2.0, level=3)
    assert ok.ok and not ok.fatal and ok.level_used is None
    bad = Attempt.failed(Outcome.NO_PATH, "no path from the grasp to the bin", fatal=True)
    assert not bad.ok and bad.fatal and bad.reason.startswith("no path")


def test_every_stored_action_record_reads_back():
    """Every action record under experiments/results and assets reads back: through its
    outcome, or (none today) through its status in a legacy format."""
    root = Path(__file__).resolve().parents[2]
    n = 0
    for path in [
        *(root / "experiments" / "results").rglob("*.json"),
        *(root / "assets").rglob("*.json"),
    ]:
        text = path.read_text()
        if '"status"' not in text:
            continue
        todo = [json.loads(text)]
        while todo:
            obj = todo.pop()
            if isinstance(obj, dict):
                if "item" in obj and isinstance(obj.get("status"), str):
                    MeasuredAction.from_record(obj)
                    n += 1
                todo.extend(obj.values())
            elif isinstance(obj, list):
                todo.extend(obj)
    assert n > 10_000

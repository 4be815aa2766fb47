import json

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
    assert legacy_outcome("placed: off target by 80 mm") is Outcome.OFF_TARGET
    assert legacy_outcome("failed: face top not graspable (x) (outside the bin: r)") is (
        Outcome.OUTSIDE
    )
    assert MeasuredAction.from_record({"item": 1, "status": "placed"}).outcome.on_target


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

"""A short closed-loop episode: valid record, typed outcomes, deterministic, never silent."""

import pytest

from step_sim.bridge.closed_loop import run_closed_loop
from step_sim.bridge.physics_record import without_wall_clock
from step_sim.control.measure import MeasuredAction
from step_sim.control.outcome import Outcome
from step_sim.episodes import EpisodeSpec
from step_sim.errors import SimulationError
from step_sim.packing import validate_record
from step_sim.packing.support import SupportCase

# seed 0, episode 1, two actions: one box left as a grid obstacle, one outside the bin
SPEC = EpisodeSpec(policy="top-face-space", task="pack_buffer3", seed=0, index=1, max_items=2)


@pytest.fixture(scope="module")
def record():
    return run_closed_loop(SPEC.build()).record


def test_record_validates_and_accounts_for_every_action(record):
    validate_record(record)
    acts = record["sim"]["actions"]
    entries = record["placements"] + record.get("removed", [])
    assert len(acts) == len(entries) == 2
    assert sorted(a["item"] for a in acts) == sorted(e["item"] for e in entries)
    by_item = {e["item"]: e for e in entries}
    for a in acts:
        assert by_item[a["item"]]["time_cost"] == pytest.approx(a["total_s"], abs=1e-3)
    assert record["cost_model"]["name"] == "measured"
    assert record["env"]["placement"] == "heuristic-tool"  # the default of physics episodes


def test_outcomes_round_trip_through_the_record(record):
    acts = record["sim"]["actions"]
    outcomes = [MeasuredAction.from_record(a).outcome for a in acts]
    for a, o in zip(acts, outcomes, strict=True):
        assert Outcome(a["outcome"]) is o
        back = MeasuredAction.from_record(a).to_record()
        assert back == {k: a[k] for k in back}
    assert record["sim"]["outcomes"] == {o.value: outcomes.count(o) for o in Outcome}
    # placements are exactly the on-target actions; an OUTSIDE box left no grid obstacle
    placed = {a["item"] for a in acts if a["outcome"] == "placed"}
    assert placed == {p["item"] for p in record["placements"]}
    for r in record.get("removed", []):
        a = next(a for a in acts if a["item"] == r["item"])
        assert (r["block"] is None) == (a["outcome"] == Outcome.OUTSIDE.value)
    assert record["sim"]["outside_bin"] == outcomes.count(Outcome.OUTSIDE)


def test_actions_carry_what_the_csv_needs(record):
    for a in record["sim"]["actions"]:
        assert a["face"] in ("top", "front", "back", "left", "right")
        assert a["surface"] in (0, 1, 2) and a["mass_kg"] > 0
        assert a["level"] >= 0 and a["start_level"] >= 0
        assert a["planned_s"] >= 0
        assert a["support"] in {c.value for c in SupportCase}
        assert len(a["cell"]) == 3 and all(0 <= v < 10 for v in a["cell"])
        assert 0 <= a["slot"] < record["buffer_size"]  # the belt slot = the buffer position
        assert 0 <= a["settle_xy_mm"] <= a["settle_mm"] + 1e-6
    assert isinstance(record["sim"]["rejected"], list)


def test_an_episode_that_hits_the_box_limit_says_so(record):
    # the cell holds k + max_items boxes; the grid could go on, so the record says why not
    assert record["sim"]["stopped"] == "the cell holds 5 boxes (2 actions)"


def test_the_same_physics_seed_gives_the_same_record(record):
    again = run_closed_loop(SPEC.build()).record
    assert without_wall_clock(again) == without_wall_clock(record)


def test_a_grid_spec_is_refused():
    with pytest.raises(SimulationError, match="no physics task"):
        run_closed_loop(EpisodeSpec(policy="top-face-space").build())


def test_an_episode_at_a_seal_scale_grips_with_it_and_its_record_says_so():
    from step_sim.sim.gripper import SealModel

    spec = EpisodeSpec(policy="top-face-space", task="pack_buffer3", seed=0, index=1,
                       max_items=1, seal_scale=0.7)  # fmt: skip
    done = run_closed_loop(spec.build())
    rec = done.record
    validate_record(rec)
    assert done.cell_env.task.gripper.seal == SealModel.scaled(0.7)  # cell and mask agree
    assert (
        rec["sim"]["seal_scale"] == 0.7 and rec["env"]["face_filter"] == "cell-grip-seal0.7-creep"
    )


def test_the_shipped_seal_is_no_input_of_the_record(record):
    assert "seal_scale" not in record["sim"] and record["env"]["face_filter"] == "cell-grip-creep"


def test_a_refusal_names_the_placement_it_refused(monkeypatch):
    # the arm refuses the first decision with the box still on the belt: the record says
    # which cells, size and belt slot the refused item-face was planned for
    from step_sim.control.executor import Executor

    execute = Executor.execute
    calls = []

    def refuse_first(self, box, item, face, dest, start_level=0, creep=False):
        calls.append(item)
        if len(calls) == 1:
            return MeasuredAction(item=item, outcome=Outcome.COLLISION, reason="refused here")
        return execute(self, box, item, face, dest, start_level, creep)

    monkeypatch.setattr(Executor, "execute", refuse_first)
    rec = run_closed_loop(
        EpisodeSpec(policy="top-face-space", task="pack_buffer3", seed=0, max_items=1).build()
    ).record
    validate_record(rec)
    (refusal,) = rec["sim"]["rejected"]
    assert refusal["outcome"] == "collision" and refusal["item"] == calls[0]
    dims = next(it["dims"] for it in rec["items"] if it["id"] == refusal["item"])
    assert sorted(refusal["size"]) == sorted(dims)
    grid = rec["bin_size"]
    cells = zip(refusal["cell"], refusal["size"], grid, strict=True)
    assert all(0 <= c and c + s <= g for c, s, g in cells)
    assert refusal["slot"] in range(3) and isinstance(refusal["rotated"], bool)

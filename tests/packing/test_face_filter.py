"""EnvConfig.face_filter: the item-faces an executing cell can carry mask the others, and an
item with none goes down the reject lane as it arrives; records stay valid."""

from dataclasses import dataclass

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.packing import FACES, PackingEnv, validate_record
from step_sim.packing.baselines import ReorientSpacePolicy
from step_sim.packing.face_filter import FILTERED_REASON
from step_sim.packing.faces import N_FACES


@dataclass
class _EveryFourth:
    """Refuses every face of items 0, 4, 8, ...; the others only by top and left."""

    name: str = "test-filter"

    def allowed(self, item, faces) -> frozenset[str]:
        return frozenset() if item.id % 4 == 0 else frozenset({"top", "left"}) & faces

    def last_resort(self, item, faces) -> bool:
        return False


def _play(env, seed=3, withdraw_every=None):
    obs, _ = env.reset(seed=seed)
    pol = ReorientSpacePolicy()
    done, n = False, 0
    while not done:
        mask = obs["action_mask"].reshape(-1, N_FACES).astype(bool)
        for slot, item in enumerate(env.buffer):
            assert item.id % 4 != 0
            assert {FACES[f] for f in np.flatnonzero(mask[slot])} <= {"top", "left"}
        before = env.bin.copy()
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        done, n = term or trunc, n + 1
        if withdraw_every and n % withdraw_every == 0:
            obs, term = env.withdraw_last(before, None, time_cost=1.0, reason="test")
            done = term or trunc
    return env


@pytest.mark.parametrize("withdraw_every", [None, 2])
def test_filtered_items_go_down_the_reject_lane_and_the_record_validates(withdraw_every):
    env = _play(
        PackingEnv(buffer_size=3, face_filter=_EveryFourth()), withdraw_every=withdraw_every
    )
    rec = env.record("reorient-space", [0.5, 0.5])
    filtered = [r["item"] for r in rec["removed"] if r["reason"] == FILTERED_REASON]
    assert filtered == env.filtered and len(filtered) >= 3
    assert all(i % 4 == 0 for i in filtered)
    assert {p["face"] for p in rec["placements"]} <= {"top", "left"}
    assert rec["env"]["face_filter"] == "test-filter"
    validate_record(rec)


def test_restore_takes_back_the_items_a_step_filtered():
    env = PackingEnv(buffer_size=3, face_filter=_EveryFourth())
    obs, _ = env.reset(seed=3)
    pol = ReorientSpacePolicy()
    n0 = len(env.filtered)
    while True:
        snap = env.snapshot()
        obs, *_ = env.step(pol.act(env, obs, None))
        if len(env.filtered) > n0:
            break
        n0 = len(env.filtered)
    env.restore(snap)
    assert len(env.filtered) == n0


def test_without_a_filter_every_allowed_face_stays():
    env = PackingEnv(buffer_size=3)
    env.reset(seed=3)
    assert env.filtered == [] and env.cell_faces(env.buffer[0]) == frozenset(FACES)


def test_a_filter_that_refuses_everything_is_an_error_not_an_endless_draw():
    @dataclass
    class _Nothing:
        name: str = "nothing"

        def allowed(self, item, faces):
            return frozenset()

        def last_resort(self, item, faces):
            return False

    with pytest.raises(ConfigError, match="refused every face"):
        PackingEnv(buffer_size=3, face_filter=_Nothing()).reset(seed=0)


def test_a_slot_filter_masks_a_face_in_its_slot_only():
    import numpy as np

    from step_sim.packing import FACES, PackingEnv

    class NoLeftInSlot0:
        name = "no-left-in-slot-0"

        def allowed_at(self, item, slot, faces):
            return faces - {"left"} if slot == 0 else faces

    env = PackingEnv(buffer_size=3, slot_filter=NoLeftInSlot0())
    plain = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=2)
    ref, _ = plain.reset(seed=2)
    left = FACES.index("left")
    assert ref["action_mask"][left] == 1 and obs["action_mask"][left] == 0
    want = ref["action_mask"].copy()
    want[left] = 0
    assert np.array_equal(obs["action_mask"], want)  # the other slots keep their left faces
    assert env.record("x", (0.5, 0.5))["env"]["slot_filter"] == "no-left-in-slot-0"
    assert "slot_filter" not in plain.record("x", (0.5, 0.5))["env"]


@dataclass
class _BigOnesLastResort:
    """Every face of every item; items with a side of 5 cells only as a last resort."""

    name: str = "big-last-resort"

    def allowed(self, item, faces) -> frozenset[str]:
        return frozenset(faces)

    def last_resort(self, item, faces) -> bool:
        return max(item.dims) == 5


def test_a_last_resort_item_that_fits_nowhere_goes_down_the_lane_from_the_buffer():
    from step_sim.packing.face_filter import STUCK_REASON

    filt = _BigOnesLastResort()
    env = PackingEnv(buffer_size=3, face_filter=filt)
    obs, _ = env.reset(seed=5)
    pol, done = ReorientSpacePolicy(), False
    while not done:
        mask = obs["action_mask"].reshape(3, -1)
        for slot, item in enumerate(env.buffer):
            # no last-resort item waits in the buffer without a position for some face
            assert not filt.last_resort(item, None) or mask[slot].any(), item
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        done = term or trunc
    rec = env.record("reorient-space", [0.5, 0.5])
    stuck = [r for r in rec["removed"] if r["reason"] == STUCK_REASON]
    assert stuck and env.stuck == [r["item"] for r in stuck]  # the test means something
    by_id = {it["id"]: it for it in rec["items"]}
    assert all(max(by_id[r["item"]]["dims"]) == 5 for r in stuck)
    assert not {r["item"] for r in stuck} & {p["item"] for p in rec["placements"]}
    # without last resorts the same episode keeps them waiting (today's game)
    plain = PackingEnv(buffer_size=3, face_filter=_EveryFourth())
    plain.reset(seed=5)
    assert plain.stuck == []

"""PackingEnv.forbid: an item-face the executor cannot carry out is masked, and the policy
decides again from the state before the step."""

import numpy as np
import pytest

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing import FACES, PackingEnv
from step_sim.packing.placement_tool import on_spots


def test_forbid_masks_the_pair_and_restore_replays_the_decision():
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=4)
    snap = env.snapshot()
    ids = [it.id for it in env.buffer]
    a = int(np.flatnonzero(obs["action_mask"])[0])
    slot, fi = divmod(a, len(FACES))
    item = env.buffer[slot].id
    env.step(a)
    env.restore(snap)
    obs2, done = env.forbid(item, FACES[fi])
    assert not done
    assert obs2["action_mask"][a] == 0
    assert [it.id for it in env.buffer] == ids  # the item is back in its slot
    # every other action the mask allowed before is still allowed
    before = obs["action_mask"].copy()
    before[a] = 0
    assert np.array_equal(obs2["action_mask"], before)
    assert env.forbidden == {(item, FACES[fi])}
    env.reset(seed=4)
    assert env.forbidden == set()


def test_forbidding_every_face_of_the_buffer_ends_the_episode():
    env = PackingEnv(buffer_size=1)
    env.reset(seed=0)
    item = env.buffer[0].id
    done = False
    for face in FACES:
        _, done = env.forbid(item, face)
    assert done


def test_forbid_names_the_allowed_faces():
    env = PackingEnv(buffer_size=1)
    env.reset(seed=0)
    with pytest.raises(ConfigError, match="allowed: top, front"):
        env.forbid(env.buffer[0].id, "bottom")


def test_a_diverted_item_leaves_the_buffer_and_the_record_validates():
    from step_sim.packing import validate_record

    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=2)
    env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    gone = env.buffer[1].id
    obs, done = env.divert(gone, "test")
    assert gone not in [it.id for it in env.buffer] and len(env.buffer) == 3 and not done
    while not done:
        obs, _, term, trunc, _ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
        done = term or trunc
    rec = env.record("test", (0.5, 0.5))
    assert [r["item"] for r in rec["removed"]] == [gone]
    assert rec["removed"][0]["block"] is None and rec["removed"][0]["time_cost"] == 0.0
    validate_record(rec)


def _tool_env(seed: int = 3):
    env = PackingEnv(buffer_size=3, placement="contact-tool")
    obs, _ = env.reset(seed=seed)
    return env, obs


def test_exclude_spot_proposes_the_item_elsewhere_and_keeps_its_faces():
    env, obs = _tool_env()
    snap = env.snapshot()
    a = int(np.flatnonzero(obs["action_mask"])[0])
    slot, fi = divmod(a, len(FACES))
    item = env.buffer[slot].id
    row = obs["item_faces"][a].astype(int)
    size, pos = tuple(row[:3]), tuple(row[3:6])
    spot = (pos[0], pos[1], pos[0] + size[0], pos[1] + size[1])
    env.step(a)
    env.restore(snap)
    obs2, done = env.exclude_spot(item, pos, size)
    assert not done and obs2["action_mask"][a] == 1  # the face stays offered
    # no face of the item is proposed overlapping the spot any more, and its new proposal
    # is the module's best one off the spot
    for f in range(len(FACES)):
        b = slot * len(FACES) + f
        if obs2["action_mask"][b]:
            r = obs2["item_faces"][b].astype(int)
            assert not on_spots({spot}, r[3:5], r[:2])
    placed = env._info[env.buffer[slot].dims][fi]
    moved, _ = env.placement.propose_excluding(env.bin, placed, {spot})
    np.testing.assert_array_equal(obs2["item_faces"][a], moved.astype(np.float32))
    # the other items' proposals do not change
    other = [b for b in range(len(FACES) * 3) if b // len(FACES) != slot]
    np.testing.assert_array_equal(obs2["item_faces"][other], obs["item_faces"][other])
    env.step(a)  # the moved proposal is a valid placement
    assert not on_spots({spot}, env.placements[-1].position, env.placements[-1].size)
    assert env.excluded == {item: {spot}}
    env.reset(seed=3)
    assert env.excluded == {}


def test_a_module_without_propose_excluding_masks_the_item_faces_on_the_spot():
    env = PackingEnv(buffer_size=3)  # heuristic: no propose_excluding
    obs, _ = env.reset(seed=3)
    a = int(np.flatnonzero(obs["action_mask"])[0])
    row = obs["item_faces"][a].astype(int)
    obs2, _ = env.exclude_spot(env.buffer[a // len(FACES)].id, row[3:6], row[:3])
    assert obs2["action_mask"][a] == 0


def test_exclude_spot_names_a_bad_item_or_position():
    env, _ = _tool_env()
    with pytest.raises(InvalidActionError, match="not drawn"):
        env.exclude_spot(10_000, (0, 0, 0), (1, 1, 1))
    with pytest.raises(ConfigError, match="x and y in grid cells"):
        env.exclude_spot(env.buffer[0].id, (0,), (1, 1, 1))


def test_on_spots_is_footprint_overlap():
    spots = {(2, 2, 4, 5)}
    assert on_spots(spots, (3, 4, 0), (1, 1, 1))
    assert on_spots(spots, (0, 0, 0), (3, 3, 1))
    assert not on_spots(spots, (4, 2, 0), (2, 2, 1))  # touches the x1 edge only
    assert not on_spots(spots, (0, 5, 0), (9, 1, 1))  # touches the y1 edge only
    assert not on_spots(set(), (0, 0, 0), (9, 9, 9))

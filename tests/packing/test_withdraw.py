"""Obstacles in the grid (BinState.block) and withdrawn placements (PackingEnv.withdraw_last),
as the closed-loop physics bridge uses them."""

import copy

import numpy as np
import pytest

from step_sim.errors import InvalidActionError, RecordError
from step_sim.packing import BinState, PackingEnv, validate_record
from step_sim.packing.baselines import ReorientSpacePolicy


def test_block_raises_heightmap_without_counting_volume():
    b = BinState((4, 4, 4))
    b.place((2, 2, 1), (0, 0, 0))
    v0 = b.version
    b.block((1, 1, 0), (3, 3, 2))
    assert b.version != v0
    np.testing.assert_array_equal(
        b.heightmap, [[1, 1, 0, 0], [1, 2, 2, 0], [0, 2, 2, 0], [0, 0, 0, 0]]
    )
    assert b.placed_volume == 4 and b.n_placed == 1
    # a block below the surface leaves it alone
    b.block((0, 0, 0), (1, 1, 1))
    assert b.heightmap[0, 0] == 1
    assert not b.can_place((1, 1, 1), (1, 1, 0)) and b.can_place((2, 2, 1), (1, 1, 2))


@pytest.mark.parametrize(
    "lo, hi", [((0, 0, 0), (0, 1, 1)), ((0, 0, 0), (5, 1, 1)), ((-1, 0, 0), (1, 1, 1))]
)
def test_block_rejects_empty_or_outside(lo, hi):
    with pytest.raises(InvalidActionError, match="cannot block"):
        BinState((4, 4, 4)).block(lo, hi)


def _play_with_withdrawals(seed=5, every=3):
    """An episode in which every ``every``-th placement is withdrawn: odd ones leave an
    obstacle where the item 'came to rest' (its own planned cells), even ones leave the bin."""
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=seed)
    pol = ReorientSpacePolicy()
    done, n = False, 0
    while not done:
        before = env.bin.copy()
        obs, _, term, trunc, info = env.step(pol.act(env, obs, None))
        done = term or trunc
        n += 1
        if n % every == 0:
            pl = info["placement"]
            hi = np.add(pl.position, pl.size)
            block = (pl.position, tuple(hi)) if (n // every) % 2 else None
            util = env.bin.utilization
            obs, term = env.withdraw_last(before, block, time_cost=7.5, reason="test")
            assert env.bin.utilization < util
            done = term or trunc
    return env


def test_withdraw_last_keeps_accounting_and_record_validates():
    env = _play_with_withdrawals()
    rec = env.record("reorient-space", [1.0, 0.0])
    removed = rec["removed"]
    assert removed and {r["time_cost"] for r in removed} == {7.5}
    assert any(r["block"] is None for r in removed) and any(r["block"] for r in removed)
    placed = {p["item"] for p in rec["placements"]}
    gone = {r["item"] for r in removed}
    assert not placed & gone
    # every item that left the buffer is a placement or a removal: none lost
    assert len(rec["items"]) - 3 <= len(placed) + len(gone) <= len(rec["items"])
    assert rec["total_time"] == pytest.approx(
        sum(p["time_cost"] for p in rec["placements"]) + 7.5 * len(removed)
    )
    validate_record(rec)
    # the validator replays the obstacles: dropping one breaks a later placement on it, or
    # the item accounting
    for j in range(len(removed)):
        bad = copy.deepcopy(rec)
        del bad["removed"][j]
        with pytest.raises(RecordError):
            validate_record(bad)


def test_validator_checks_removed_entries():
    env = _play_with_withdrawals()
    rec = env.record("reorient-space", [1.0, 0.0])
    j = next(i for i, r in enumerate(rec["removed"]) if r["block"])
    cases = {
        "block outside": (lambda r: r["removed"][j].update(block=[[0, 0, 0], [99, 1, 1]]), "block"),
        "after": (lambda r: r["removed"][j].update(after=-1), "after"),
        "twice": (
            lambda r: r["removed"][j].update(item=r["placements"][0]["item"]),
            "twice|window",
        ),
        "cost": (lambda r: r["removed"][j].update(time_cost=float("nan")), "time_cost"),
        "total": (lambda r: r.update(total_time=r["total_time"] - 7.5), "total_time"),
    }
    for name, (edit, msg) in cases.items():
        bad = copy.deepcopy(rec)
        edit(bad)
        with pytest.raises(RecordError, match=msg):
            validate_record(bad)
        del name


def test_withdraw_last_needs_a_placement():
    env = PackingEnv(buffer_size=2)
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="withdraw"):
        env.withdraw_last(env.bin.copy())


def test_without_withdrawals_record_is_unchanged():
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=2)
    env.step(int(np.flatnonzero(obs["action_mask"])[0]))
    assert "removed" not in env.record("x", [1.0, 0.0])


def _play_with_obstacles(seed=2, every=4):
    """An episode in which after every ``every``-th placement the last placed item is
    'found moved': the column beside it becomes an obstacle up to the bin top."""
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=seed)
    pol = ReorientSpacePolicy()
    done, n, blocks = False, 0, []
    while not done:
        obs, _, term, trunc, info = env.step(pol.act(env, obs, None))
        done = term or trunc
        n += 1
        if n % every == 0 and not done:
            pl = info["placement"]
            x = min(pl.position[0] + pl.size[0], env.bin.size[0] - 1)
            block = ((x, pl.position[1], 0), (x + 1, pl.position[1] + 1, env.bin.size[2]))
            volume = env.bin.placed_volume
            obs, done = env.obstruct(block, pl.item, "test")
            assert env.bin.heightmap[x, pl.position[1]] == env.bin.size[2]
            assert env.bin.placed_volume == volume  # the item stays placed, nothing added
            blocks.append(block)
    return env, blocks


def test_obstruct_is_recorded_and_replayed():
    env, blocks = _play_with_obstacles()
    rec = env.record("reorient-space", [1.0, 0.0])
    assert len(rec["obstacles"]) == len(blocks) > 0
    assert rec["obstacles"][0]["block"] == [list(blocks[0][0]), list(blocks[0][1])]
    validate_record(rec)
    # the replay applies them: one moved under the last placement's cells breaks it
    bad = copy.deepcopy(rec)
    last = bad["placements"][-1]
    x, y, _ = last["position"]
    n = len(bad["placements"]) - 1
    bad["obstacles"][0] |= {"after": n, "block": [[x, y, 0], [x + 1, y + 1, 10]]}
    with pytest.raises(RecordError, match=f"placement {n}"):
        validate_record(bad)


def test_obstacle_before_its_item_is_placed_is_rejected():
    env, _ = _play_with_obstacles()
    rec = env.record("reorient-space", [1.0, 0.0])
    rec["obstacles"][0]["after"] = 0
    with pytest.raises(RecordError, match=r"obstacles\[0\] item .* was not placed before it"):
        validate_record(rec)
    rec["obstacles"][0] = {"item": 0}
    with pytest.raises(RecordError, match=r"obstacles\[0\] needs 'item', 'after', 'block'"):
        validate_record(rec)


def test_obstruct_takes_a_placed_item():
    env = PackingEnv(buffer_size=3)
    env.reset(seed=0)
    with pytest.raises(InvalidActionError, match="item 0 is not placed"):
        env.obstruct(((0, 0, 0), (1, 1, 1)), 0)

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing import BinState, HeuristicPlacement
from step_sim.packing.ems import compute_ems
from step_sim.packing.reference import naive_ems, naive_propose
from step_sim.packing.support import is_stable, point_in_hull

from .helpers import Voxels, in_hull_lp

sizes = st.tuples(st.integers(1, 4), st.integers(1, 4), st.integers(1, 4))


@settings(max_examples=25, deadline=None)
@given(
    bin_size=st.tuples(st.integers(3, 7), st.integers(3, 7), st.integers(3, 8)),
    stream=st.lists(sizes, min_size=1, max_size=40),
)
def test_random_streams_keep_every_invariant(bin_size, stream):
    b = BinState(bin_size)
    vox = Voxels(bin_size)
    hp = HeuristicPlacement()
    volume = 0
    for size in stream:
        p = hp.propose(b, size)
        q = naive_propose(b, size)
        assert p == q  # fast path equals brute force (position, rotation, size)
        if p is None:
            continue
        assert sorted(p.size) == sorted(size)
        assert b.can_place(p.size, p.position)
        vox.add(p.size, p.position)  # in bounds, no overlap, support (independent check)
        b.place(p.size, p.position)
        volume += size[0] * size[1] * size[2]
        assert b.utilization == pytest.approx(volume / np.prod(bin_size))
        assert b.utilization == pytest.approx(vox.occ.sum() / vox.occ.size)
        e = b.ems(max_n=10_000)
        assert np.array_equal(e, naive_ems(b.heightmap, bin_size[2]))
        for x1, y1, z1, x2, y2, z2 in e:  # empty against the voxels
            assert not vox.occ[x1:x2, y1:y2, z1:z2].any()


def test_empty_bin_has_one_ems_and_sorting():
    b = BinState((4, 3, 5))
    assert b.ems().tolist() == [[0, 0, 0, 4, 3, 5]]
    b.place((2, 3, 1), (0, 0, 0))
    e = b.ems()
    assert e.tolist() == [[2, 0, 0, 4, 3, 5], [0, 0, 1, 4, 3, 5]]
    keys = [(r[2], r[1], r[0]) for r in e.tolist()]
    assert keys == sorted(keys)


def test_ems_cap():
    rng = np.random.default_rng(0)
    h = rng.integers(0, 6, size=(8, 8))
    full = compute_ems(h, 10)
    assert len(full) > 5
    b = BinState((8, 8, 10))
    b.heightmap[:] = h
    b.version = -1  # hand-edited height map: invalidate the cache
    assert np.array_equal(b.ems(max_n=5), full[:5])


def test_place_rejects_with_reason():
    b = BinState((4, 4, 4))
    b.place((2, 2, 2), (0, 0, 0))
    with pytest.raises(InvalidActionError, match="leaves the bin"):
        b.place((3, 1, 1), (2, 0, 0))
    with pytest.raises(InvalidActionError, match="overlaps"):
        b.place((1, 1, 1), (1, 1, 1))
    with pytest.raises(InvalidActionError, match="floats"):
        b.place((1, 1, 1), (3, 3, 1))
    with pytest.raises(InvalidActionError, match="support"):
        b.place((2, 4, 1), (1, 0, 2))  # 2 of 8 cells at z=2, centre (2, 2) off their hull
    assert b.can_place((2, 2, 1), (0, 0, 2))


def test_support_rule_cases():
    h = np.zeros((4, 4), dtype=np.int32)
    h[0, 0] = h[3, 3] = 2
    # two supporting cells on the diagonal: footprint centre (2, 2) is on the segment
    assert is_stable(h, (4, 4, 1), (0, 0, 2))
    h[3, 3] = 0
    h[0, 3] = 2  # two cells on one edge: centre off the segment
    assert not is_stable(h, (4, 4, 1), (0, 0, 2))
    h[:] = 0
    h[1:3, 1:3] = 1  # 4 of 16 cells, centre inside their square
    assert is_stable(h, (4, 4, 1), (0, 0, 1))
    h[:] = 0
    h[:3, :] = 1  # 12 of 16 cells: more than half
    assert is_stable(h, (4, 4, 1), (0, 0, 1))
    h[:] = 0
    h[:2, :] = 1  # exactly half, and the centre x = 2 lies beyond the hull (x <= 1.5)
    assert not is_stable(h, (4, 4, 1), (0, 0, 1))


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.integers(0, 6), st.integers(0, 6)), max_size=8),
    st.tuples(st.integers(0, 6), st.integers(0, 6)),
)
def test_point_in_hull_matches_lp(points, p):
    ours = point_in_hull(points, p)
    lp = in_hull_lp(np.array(points, dtype=float).reshape(-1, 2), np.array(p, dtype=float))
    assert ours == lp


def test_copy_is_independent():
    b = BinState((4, 4, 4))
    b.place((1, 1, 1), (0, 0, 0))
    c = b.copy()
    c.place((1, 1, 1), (1, 0, 0))
    assert b.heightmap[1, 0] == 0 and c.heightmap[1, 0] == 1
    assert b.ems().tolist() != c.ems().tolist()
    assert b.utilization == 1 / 64 and c.utilization == 2 / 64


@pytest.mark.parametrize("size", [(0, 1, 1), (1, 2), (2.5, 1, 1)])
def test_bad_bin_size(size):
    with pytest.raises(ConfigError, match="bin size"):
        BinState(size)


def test_numpy_and_compiled_paths_agree():
    """The numba kernels (when installed) and the numpy fallbacks give identical results."""
    from step_sim.packing._kernels import HAVE_NUMBA
    from step_sim.packing.ems import compute_ems_numpy

    if not HAVE_NUMBA:
        pytest.skip("numba not installed: only the numpy path exists")
    rng = np.random.default_rng(0)
    fast, slow = HeuristicPlacement(), HeuristicPlacement(use_kernel=False)
    for _ in range(20):
        b = BinState((7, 6, 9))
        for _ in range(40):
            sizes = [tuple(int(v) for v in rng.integers(1, 5, 3)) for _ in range(5)]
            got = fast.propose_many(b, sizes)
            assert got == slow.propose_many(b, sizes)
            assert np.array_equal(b.ems(1000), compute_ems_numpy(b.heightmap, 9))
            if got[0] is None:
                break
            b.place(got[0].size, got[0].position)


def test_numpy_ems_memo_survives_being_cleared(monkeypatch):
    """Regression: clearing the full level memo mid-call lost levels of that call."""
    from step_sim.packing import ems

    monkeypatch.setattr(ems, "_LEVEL_CACHE_MAX", 3)
    monkeypatch.setattr(ems, "_LEVEL_CACHE", {})
    rng = np.random.default_rng(5)
    h = rng.integers(0, 6, size=(5, 4))
    for _ in range(30):  # small edits: most levels hit the memo, a few are new
        h[rng.integers(5), rng.integers(4)] = rng.integers(0, 6)
        assert np.array_equal(ems.compute_ems_numpy(h, 7), naive_ems(h, 7))


@settings(max_examples=20, deadline=None)
@given(
    bin_size=st.tuples(st.integers(3, 6), st.integers(3, 6), st.integers(3, 7)),
    stream=st.lists(sizes, min_size=1, max_size=30),
)
def test_contact_placement_invariants_and_paths_agree(bin_size, stream):
    from step_sim.packing.placement import ContactPlacement, contact_score

    b = BinState(bin_size)
    vox = Voxels(bin_size)
    fast, slow = ContactPlacement(), ContactPlacement(use_kernel=False)
    for size in stream:
        p = fast.propose(b, size)
        assert p == slow.propose(b, size)
        if p is None:
            continue
        assert p.key == contact_score(b.heightmap, bin_size[2], p.size, p.position)
        vox.add(p.size, p.position)
        b.place(p.size, p.position)


def test_contact_score_prefers_filling_holes_and_walls():
    from step_sim.packing.placement import ContactPlacement

    b = BinState((4, 4, 4))
    b.place((4, 3, 2), (0, 0, 0))  # leaves a 4x1 trench along y = 3
    p = ContactPlacement().propose(b, (4, 1, 2))
    assert p.position == (0, 3, 0)  # into the trench: no hollow cells, walls on 3 sides
    q = HeuristicPlacement().propose(b, (4, 1, 2))
    assert q.position == (0, 3, 0)
    r = ContactPlacement().propose(b, (2, 2, 1))
    assert r.position[2] == 2 and r.position[0] in (0, 2)  # on top, against a wall


def test_side_contact_counts_wall_and_neighbour_cell_faces():
    from step_sim.packing.placement import side_contact

    h = np.zeros((10, 10), np.int64)
    # a 2x2x2 item in the corner: two walls of 2x2 cell faces each
    assert side_contact(h, (2, 2, 2), (0, 0, 0)) == 8
    # a neighbour column of height 1 along its +x side adds one cell face per touching column
    h[2, 0:2] = 1
    assert side_contact(h, (2, 2, 2), (0, 0, 0)) == 10
    # a neighbour taller than the item only counts up to the item's top
    h[2, 0:2] = 7
    assert side_contact(h, (2, 2, 2), (0, 0, 0)) == 12
    # resting on a step of height 1: the column below its bottom does not touch its sides
    h[:] = 0
    h[3:5, 3:5] = 1
    assert side_contact(h, (2, 2, 1), (3, 3, 1)) == 0


def test_support_case_names_the_part_of_the_rule_that_holds():
    from step_sim.packing.support import SupportCase, is_stable, support_case

    hm = np.zeros((10, 10), int)
    assert support_case(hm, (2, 2, 1), (0, 0, 0)) is SupportCase.FLOOR
    hm[0:2, 0:2] = 1
    assert support_case(hm, (2, 2, 1), (0, 0, 1)) is SupportCase.FULL
    hm[0:2, 0:2] = 0
    hm[0:2, 0:3] = 1
    hm[1, 2] = 0  # 5 of the 6 cells under a 2 x 3 footprint
    assert support_case(hm, (2, 3, 1), (0, 0, 1)) is SupportCase.MAJORITY
    hm[:] = 0
    hm[0, 0] = hm[2, 2] = 1  # two opposite corners of a 3 x 3 footprint: the diagonal
    assert support_case(hm, (3, 3, 1), (0, 0, 1)) is SupportCase.HULL
    hm[2, 2] = 0  # one corner only
    assert support_case(hm, (3, 3, 1), (0, 0, 1)) is SupportCase.UNSTABLE
    assert not is_stable(hm, (3, 3, 1), (0, 0, 1))


def test_support_case_agrees_with_the_rule_everywhere():
    from step_sim.packing.support import SupportCase, is_stable, support_case

    rng = np.random.default_rng(3)
    for _ in range(400):
        hm = rng.integers(0, 3, size=(10, 10))
        sx, sy = rng.integers(1, 5, size=2)
        x, y = rng.integers(0, 10 - sx + 1), rng.integers(0, 10 - sy + 1)
        z = int(hm[x : x + sx, y : y + sy].max())
        case = support_case(hm, (sx, sy, 1), (x, y, z))
        assert (case is not SupportCase.UNSTABLE) == is_stable(hm, (sx, sy, 1), (x, y, z))

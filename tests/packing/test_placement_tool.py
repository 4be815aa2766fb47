"""Tool-aware placement (placement_tool.py): brute-force check of the plate rule."""

from __future__ import annotations

import math

import numpy as np
import pytest

from step_sim.errors import ConfigError
from step_sim.packing import BinState, PackingEnv
from step_sim.packing.placement import NO_PROPOSAL, contact_score
from step_sim.packing.placement_tool import ToolAwarePlacement, on_spots, overhang_cells
from step_sim.packing.placements import make_placement
from step_sim.packing.support import is_stable

CELL = 0.08
PLATE = (0.105, 0.065)


def _bin(h, H=6) -> BinState:
    b = BinState((h.shape[0], h.shape[1], H))
    b.heightmap[:] = h
    return b


def _rule_brute(h, H, size, pos, plate=PLATE, gaps=(0, 0, 0, 0), level_ok=True) -> bool:
    """Cell by cell: a plate yaw whose rectangle meets no taller column and no wall."""
    L, W = h.shape
    sx, sy, sz = size
    x, y, z = pos
    top = z + sz
    for hx, hy in ((plate[0], plate[1]), (plate[1], plate[0])):
        # plate extent in metres, bin frame, plate centred on the footprint
        cx, cy = (x + sx / 2) * CELL, (y + sy / 2) * CELL
        x0, x1, y0, y1 = cx - hx, cx + hx, cy - hy, cy + hy
        bad = False
        for i in range(L):
            for j in range(W):
                if x <= i < x + sx and y <= j < y + sy:
                    continue
                # cell rectangle [i, i+1) * CELL overlaps the plate (open overlap, 1e-9 slack)
                if i * CELL < x1 - 1e-9 and (i + 1) * CELL > x0 + 1e-9:
                    if j * CELL < y1 - 1e-9 and (j + 1) * CELL > y0 + 1e-9:
                        if h[i, j] > top or (not level_ok and h[i, j] == top):
                            bad = True
        past = (
            -x0 > gaps[0] + 1e-9
            or x1 - L * CELL > gaps[1] + 1e-9
            or -y0 > gaps[2] + 1e-9
            or y1 - W * CELL > gaps[3] + 1e-9
        )
        if past and top < H:
            bad = True
        if not bad:
            return True
    return False


def _best_brute(h, H, size, base, **rule):
    """(key, rows) of the lowest-scored stable tool-feasible position over both rotations."""
    L, W = h.shape
    best = None
    sx0, sy0, sz = size
    for rot, (sx, sy) in ((0, (sx0, sy0)), (1, (sy0, sx0))):
        for x in range(L - sx + 1):
            for y in range(W - sy + 1):
                z = int(h[x : x + sx, y : y + sy].max())
                if z + sz > H or not is_stable(h, (sx, sy, sz), (x, y, z)):
                    continue
                if not _rule_brute(h, H, (sx, sy, sz), (x, y, z), **rule):
                    continue
                if base == "contact":
                    key = contact_score(h, H, (sx, sy, sz), (x, y, z))
                else:
                    key = z * L * W + x * W + y
                if best is None or key < best[0]:
                    best = (key, (sx, sy, sz, x, y, z, rot))
    return best


def test_overhang_cells():
    # 76 mm boxes on 80 mm cells: a 1-cell face leaves 65 / 25 mm of plate each side
    assert overhang_cells(0.105, 1, CELL) == 1
    assert overhang_cells(0.065, 1, CELL) == 1
    assert overhang_cells(0.105, 2, CELL) == 1
    assert overhang_cells(0.065, 2, CELL) == 0
    assert overhang_cells(0.105, 3, CELL) == 0
    assert overhang_cells(0.25, 1, CELL) == math.ceil((0.25 - 0.04) / CELL)


def test_plate_size_matches_the_gripper():
    from step_sim.control.grasp import PLATE_HALF_M
    from step_sim.packing import placement_tool
    from step_sim.sim.layout import CellLayout

    assert placement_tool.PLATE_HALF_M == tuple(PLATE_HALF_M)
    assert placement_tool.CELL_M == CellLayout().cell_m


@pytest.mark.parametrize("base", ["heuristic", "contact"])
def test_matches_brute_force_on_random_height_maps(base):
    rng = np.random.default_rng(7)
    H = 6
    n_rejected = 0
    for trial in range(60):
        L, W = (int(v) for v in rng.integers(3, 7, 2))
        h = rng.integers(0, H + 1, (L, W)) * (rng.random((L, W)) < 0.6)
        level_ok = bool(trial % 3)
        gaps = (0.0, 0.05, 0.0, 0.2) if trial % 2 else (0.0, 0.0, 0.0, 0.0)
        mod = ToolAwarePlacement(base, cell_m=CELL, wall_gap_m=gaps, level_ok=level_ok)
        plain = make_placement(base)
        for _ in range(4):
            size = tuple(int(v) for v in rng.integers(1, 4, 3))
            b = _bin(h.astype(np.int32), H)
            rows, keys = mod.propose_array(b, [size])
            want = _best_brute(b.heightmap, H, size, base, gaps=gaps, level_ok=level_ok)
            if want is None:
                assert keys[0] == NO_PROPOSAL
            else:
                assert int(keys[0]) == want[0], (h, size)
                assert tuple(int(v) for v in rows[0]) == want[1], (h, size)
            p0 = plain.propose(_bin(h.astype(np.int32), H), size)
            if p0 is not None and (want is None or want[0] != p0.key):
                n_rejected += 1
    assert n_rejected > 0  # the random maps do exercise the rule


def test_rejects_a_small_box_between_taller_neighbours():
    # 1x1x1 box: the heuristic puts it in the floor pit at (1, 1), between columns 3 tall;
    # the 130 mm plate overhangs a 76 mm face by one cell on every side: rejected there
    h = np.full((4, 4), 3, np.int32)
    h[1, 1] = 0
    h[3, :] = 0  # a low strip along x+ the plate can reach over from z = 0
    b = _bin(h, 6)
    plain = make_placement("heuristic").propose(b, (1, 1, 1))
    assert plain.position == (1, 1, 0)
    assert not ToolAwarePlacement("heuristic").feasible(b, (1, 1, 1), (1, 1))
    p = make_placement("heuristic-tool").propose(_bin(h, 6), (1, 1, 1))
    assert p is not None and p.position != (1, 1, 0)
    # against the walls: plate past the grid edge below the wall top
    assert not ToolAwarePlacement("heuristic").feasible(
        _bin(np.zeros((4, 4), np.int32)), (1, 1, 1), (0, 2)
    )
    # a 3x3 face (240 mm) holds the whole plate: it goes into a 3x3 pit below the rims
    h2 = np.full((5, 5), 2, np.int32)
    h2[1:4, 1:4] = 0
    assert ToolAwarePlacement("contact").feasible(_bin(h2), (3, 3, 1), (1, 1))
    # a 2x2 face (160 mm) leaves 25 mm of the plate's long half past it: only flush
    h3 = np.full((4, 4), 2, np.int32)
    h3[1:3, 1:3] = 0
    assert ToolAwarePlacement("contact").feasible(_bin(h3), (2, 2, 2), (1, 1))
    assert not ToolAwarePlacement("contact").feasible(_bin(h3), (2, 2, 1), (1, 1))


def test_plate_yaw_90_is_used():
    # 2x2 footprint (160 mm square face) in a slot 2 cells wide along y, walled along x
    # by 4-tall columns: the plate's long half (105 mm) reaches 25 mm past the face, so
    # the plate fits only with its long axis along the slot (y)
    h = np.full((4, 6), 4, np.int32)
    h[1:3, :] = 0
    b = _bin(h, 6)
    mod = ToolAwarePlacement("heuristic")
    assert mod.feasible(b, (2, 2, 1), (1, 2))
    assert not ToolAwarePlacement("heuristic", plate_half_m=(0.105, 0.105)).feasible(
        b, (2, 2, 1), (1, 2)
    )
    # the same slot across x: the other yaw
    assert mod.feasible(_bin(np.ascontiguousarray(h.T), 6), (2, 2, 1), (2, 1))


def test_env_uses_it_and_keeps_the_base_where_reachable():
    env = PackingEnv(buffer_size=3, placement="contact-tool")
    assert env.placement.name == "contact-tool"
    base = make_placement("contact")
    obs, _ = env.reset(seed=3)
    done, same, differ = False, 0, 0
    while not done:
        for a in np.flatnonzero(obs["action_mask"]):
            p = env.proposal(int(a))
            assert env.placement.feasible(env.bin, p.size, p.position[:2])
            size = (p.size[1], p.size[0], p.size[2]) if p.rotated else p.size
            q = base.propose(env.bin, size)
            if env.placement.feasible(env.bin, q.size, q.position[:2]):
                assert p == q
                same += 1
            else:
                differ += 1
        a = int(np.flatnonzero(obs["action_mask"])[0])
        obs, _, term, trunc, _ = env.step(a)
        done = term or trunc
    assert same > 0 and differ > 0


def test_propose_excluding_is_the_next_best_position_off_the_spots():
    env = PackingEnv(buffer_size=3, placement="contact-tool")
    obs, _ = env.reset(seed=5)
    mod = env.placement
    done, checked = False, 0
    while not done:
        for a in np.flatnonzero(obs["action_mask"]):
            p = env.proposal(int(a))
            size = (p.size[1], p.size[0], p.size[2]) if p.rotated else p.size
            # no spot excluded: the module's own proposal's key (ties may turn either way)
            _, key = mod.propose_excluding(env.bin, size, set())
            assert key == p.key
            x, y = p.position[:2]
            spot = (x, y, x + p.size[0], y + p.size[1])
            row, key2 = mod.propose_excluding(env.bin, size, {spot})
            if key2 == NO_PROPOSAL:
                continue
            moved = tuple(int(v) for v in row[3:6])
            placed = tuple(int(v) for v in row[:3])
            assert not on_spots({spot}, moved, placed) and key2 >= key
            assert mod.feasible(env.bin, placed, moved[:2])
            assert is_stable(env.bin.heightmap, placed, moved)
            checked += 1
        obs, _, term, trunc, _ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
        done = term or trunc
    assert checked > 20


def test_bad_parameters():
    with pytest.raises(ConfigError, match="plate_half_m"):
        ToolAwarePlacement("contact", plate_half_m=(0.1,))
    with pytest.raises(ConfigError, match="wall_gap_m"):
        ToolAwarePlacement("contact", wall_gap_m=(0, 0))
    with pytest.raises(ConfigError, match="heuristic"):
        ToolAwarePlacement("nope")


def test_each_base_names_its_tool_aware_variant_once():
    from step_sim.packing.placement_tool import TOOL_AWARE
    from step_sim.packing.placements import tool_variant

    for base, variant in TOOL_AWARE.items():
        assert tool_variant(base) == variant == make_placement(variant).name
        assert tool_variant(variant) == variant  # already tool-aware
    assert tool_variant("cem") == "cem"  # no tool-aware variant

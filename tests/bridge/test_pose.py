"""Grid placement <-> box pose in the cell, and obstacle voxelization."""

import numpy as np
import pytest

from step_sim import sim
from step_sim.bridge.pose import (
    in_bin,
    obstacle_cells,
    place_target,
    placement_target,
    slide_direction,
)
from step_sim.errors import SimulationError


@pytest.fixture(scope="module")
def task():
    spec = sim.BoxSpec(0, (3, 2, 1), dict.fromkeys(sim.FACES, 0))
    env = sim.load("pack_buffer1", 0, specs=[spec])
    env.reset()
    return env.task


@pytest.mark.parametrize(
    "face, rotated, size",
    [("top", False, [3, 2, 1]), ("front", True, [1, 3, 2]), ("left", False, [2, 1, 3])],
)
def test_grid_to_world_pose(task, face, rotated, size):
    centre, R, wall = placement_target(
        task, {"face": face, "rotated": rotated, "position": [1, 2, 0], "size": size}, (3, 2, 1)
    )
    # world extents of the rotated box = grid size in cells
    np.testing.assert_allclose(np.abs(R) @ [3, 2, 1], size)
    lo = task.bin.cell_to_world(1, 2, 0)
    np.testing.assert_allclose(centre, lo + np.array(size) * task.bin.cell_m / 2)
    assert wall > centre[2]


def test_size_mismatch_raises(task):
    with pytest.raises(SimulationError, match="does not match"):
        placement_target(
            task,
            {"face": "top", "rotated": False, "position": [0, 0, 0], "size": [2, 3, 1]},
            (3, 2, 1),
        )


class _Bin:
    origin = np.array([0.5, -0.56, 0.02])
    inner = np.array([0.92, 1.12, 0.80])
    grid_origin = origin + np.array([0.06, 0.16, 0.0])  # the grid centred on the floor
    cell_m = 0.08


def test_obstacle_cells_voxelize_outward_and_clip():
    b = _Bin()
    he = np.array([0.078, 0.118, 0.038])  # a 2 x 3 x 1 box less its 4 mm clearance
    # resting exactly on cells (1..3, 2..5, 0..1): the clearance does not spill over
    p = b.grid_origin + np.array([2.0, 3.5, 0.5]) * b.cell_m
    assert obstacle_cells(b, (10, 10, 10), p, np.eye(3), he, False) == ((1, 2, 0), (3, 5, 1))
    # shifted by a third of a cell: it covers the cells it touches
    p2 = p + np.array([0.027, 0.0, 0.0])
    assert obstacle_cells(b, (10, 10, 10), p2, np.eye(3), he, False) == ((1, 2, 0), (4, 5, 1))
    # turned 90 deg about its centre: 3 x 2 cells wide, half-cell off the grid -> 4 x 3
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    assert obstacle_cells(b, (10, 10, 10), p, Rz, he, False) == ((0, 2, 0), (4, 5, 1))
    # tilted: the columns are blocked to the top
    assert obstacle_cells(b, (10, 10, 10), p, np.eye(3), he, True)[1][2] == 10
    # beyond the 10 x 10 grid, in the bin's margin: clipped, or None if all outside
    far = b.grid_origin + np.array([10.6, 11.6, 0.5]) * b.cell_m
    assert in_bin(b, far)
    assert obstacle_cells(b, (10, 10, 10), far, np.eye(3), he, False) is None
    assert in_bin(b, p) and not in_bin(b, p + [0.0, 0.0, 1.0]) and not in_bin(b, [-0.8, 0, 0.6])


def test_slide_comes_in_from_the_open_side():
    from step_sim.bridge.pose import slide_direction

    hm = np.zeros((10, 10), int)
    # a corner: walls at low x and low y, the box comes down off them, toward +x, +y
    assert slide_direction(hm, (0, 0, 0), (3, 3, 1)) == (1.0, 1.0)
    # against the high-x wall and the low-y wall
    assert slide_direction(hm, (7, 0, 0), (3, 4, 1)) == (-1.0, 1.0)
    # open on every side: straight down
    assert slide_direction(hm, (4, 4, 0), (2, 2, 1)) == (0.0, 0.0)
    # a column two cells tall beside it at low x blocks that side; on top of a two-cell
    # stack the same column is no taller than the box's bottom and does not
    hm[3, 5] = 2
    assert slide_direction(hm, (4, 4, 0), (2, 2, 1)) == (1.0, 0.0)
    assert slide_direction(hm, (4, 4, 2), (2, 2, 1)) == (0.0, 0.0)
    # boxed in on both x sides: no slide along x
    hm[6, 4] = 1
    assert slide_direction(hm, (4, 4, 0), (2, 2, 1)) == (0.0, 0.0)


def test_slide_keeps_off_a_taller_corner_column():
    from step_sim.bridge.pose import slide_direction

    # against the low-y wall and a 9-cell column at high x: offset toward -x, +y, over the
    # diagonal cell (4, 1); a free corner keeps both offsets
    hm = np.zeros((11, 14), int)
    hm[7, 0] = 9
    assert slide_direction(hm, (5, 0, 5), (2, 1, 5)) == (-1.0, 1.0)
    # that corner taller than the box's bottom: along one axis only, the one that ends
    # against the higher side (the wall)
    hm[4, 1] = 10
    assert slide_direction(hm, (5, 0, 5), (2, 1, 5)) == (0.0, 1.0)
    # a corner column no taller than the bottom is no obstacle
    hm[4, 1] = 5
    assert slide_direction(hm, (5, 0, 5), (2, 1, 5)) == (-1.0, 1.0)
    # off the walls: a 3-cell column at high x and a 6-cell one at low y; the corner
    # (4, 6) taller than the bottom: the axis of the 6-cell side is kept
    hm = np.zeros((11, 14), int)
    hm[7, 5] = 3
    hm[5, 4] = 6
    assert slide_direction(hm, (5, 5, 0), (2, 1, 1)) == (-1.0, 1.0)
    hm[4, 6] = 2
    assert slide_direction(hm, (5, 5, 0), (2, 1, 1)) == (0.0, 1.0)
    hm[5, 4], hm[7, 5] = 3, 6
    assert slide_direction(hm, (5, 5, 0), (2, 1, 1)) == (-1.0, 0.0)


def test_a_grid_edge_far_from_its_wall_is_open():
    from step_sim.bridge.pose import EDGE_OPEN_M, slide_direction
    from step_sim.sim.layout import DEFAULT_LAYOUT

    hm = np.zeros((10, 10), int)
    gaps = DEFAULT_LAYOUT.wall_gaps
    assert min(gaps) >= EDGE_OPEN_M
    # the centred grid's corner is open floor on both sides: straight down
    assert slide_direction(hm, (0, 0, 0), (3, 3, 1), gaps) == (0.0, 0.0)
    # a taller neighbour on the grid side still sends it in from the edge's side
    hm[3, 0] = 2
    assert slide_direction(hm, (0, 0, 0), (3, 3, 1), gaps) == (-1.0, 0.0)
    # a wall 1 cm off the edge is still a wall
    assert slide_direction(hm * 0, (0, 0, 0), (3, 3, 1), (0.01, 0.06, 0.16, 0.16)) == (1.0, 0.0)


def test_place_target_is_the_pose_and_the_side_the_box_comes_down_from(task):
    placement = {"face": "top", "rotated": False, "position": [0, 3, 0], "size": [3, 2, 1]}
    hm = np.zeros(task.bin.grid[:2], int)
    hm[3, 3:5] = 4  # a taller column beside the placement on its x+ side
    t = place_target(task, placement, (3, 2, 1), hm)
    centre, R, wall = placement_target(task, placement, (3, 2, 1))
    np.testing.assert_allclose(t.pos, centre)
    np.testing.assert_allclose(t.R, R)
    assert t.clear_z == wall
    assert tuple(t.slide) == slide_direction(hm, [0, 3, 0], [3, 2, 1], task.bin.layout.wall_gaps)
    assert t.slide[0] == -1  # the taller column on its x+ side: it comes down from x-


def test_the_empty_bin_holds_only_its_kept_out_blocks():
    from step_sim.bridge import empty_heightmap
    from step_sim.sim.layout import layout_for

    whole = layout_for("whole")
    hm = empty_heightmap(whole)
    assert hm.shape == tuple(whole.grid[:2])
    filled = np.zeros(hm.shape, int)
    for lo, hi in whole.keep_out:
        filled[lo[0] : hi[0], lo[1] : hi[1]] = hi[2]
    assert np.array_equal(hm, filled) and hm.max() == 2 and (hm > 0).sum() == 8
    assert not empty_heightmap(layout_for("paper")).any()

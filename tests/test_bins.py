"""The named packing bins: one definition for the grid, the cell and the records."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.bins import BINS, GridBin, bin_name, grid_bin, keep_out_json
from step_sim.errors import ConfigError, UnknownNameError
from step_sim.sim.layout import DEFAULT_LAYOUT, layout_for


def test_unknown_bin_names_the_bins():
    with pytest.raises(UnknownNameError, match="unknown bin 'pallet'; allowed: paper, whole"):
        grid_bin("pallet")


def test_keep_out_must_lie_inside_the_grid():
    with pytest.raises(ConfigError, match="must lie inside"):
        GridBin("bad", (4, 4, 4), keep_out=(((0, 0, 0), (5, 1, 1)),))


def test_the_whole_bin_covers_nine_tenths_of_the_floor_and_all_the_height():
    lay = layout_for("whole")
    L, W, H = lay.bin_inner
    gx, gy, gz = np.array(lay.grid) * lay.cell_m
    assert gx * gy / (L * W) >= 0.90
    assert gz == pytest.approx(H)
    # the paper's grid is the 80 cm cube: 62 % of the bin
    paper = layout_for("paper")
    assert np.prod(np.array(paper.grid) * paper.cell_m) / (L * W * H) == pytest.approx(
        0.621, abs=1e-3
    )
    assert paper == DEFAULT_LAYOUT


def test_the_whole_bin_keeps_out_its_near_corner_columns():
    whole = BINS["whole"]
    assert whole.size == (11, 14, 10) and whole.kept_out_cells == 16
    assert whole.cells == 1540
    assert BINS["paper"].kept_out_cells == 0


def test_a_record_names_its_bin_by_size_and_keep_out():
    whole = BINS["whole"]
    assert bin_name(whole.size, whole.keep_out) == "whole"
    assert bin_name(whole.size, keep_out_json(whole.keep_out)) == "whole"
    assert bin_name((10, 10, 10)) == "paper"
    assert bin_name(whole.size) is None  # the whole grid without its fillers is custom
    assert bin_name((5, 5, 5)) is None

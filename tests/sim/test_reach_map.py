"""The collision-aware reach map: every bin cell and conveyor slot the grid may use is
reached tool-down by a descent on which neither arm nor gripper touches the cell."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest

from step_sim import sim
from step_sim.bins import BINS
from step_sim.commands.reach_map import write_reach_map
from step_sim.sim.boxes import BoxSpec
from step_sim.sim.layout import DEFAULT_LAYOUT, layout_for
from step_sim.sim.reach_map import KNOWN_UNREACHABLE, collision_reach_map

# the columns where reach is tight: near corners and edges, far corners, far middle
HARD_COLUMNS = [(0, 0), (1, 0), (0, 1), (1, 1), (0, 9), (1, 8), (9, 0), (9, 9), (9, 5)]
# the whole bin's: the corner fillers and their neighbours, the flush side walls, the far
# wall's corners and middle
WHOLE_HARD_COLUMNS = [(0, 0), (1, 1), (2, 0), (0, 2), (2, 13), (0, 11), (5, 0), (5, 13),
                      (10, 0), (10, 13), (10, 7)]  # fmt: skip


ASSETS = Path(__file__).resolve().parents[2] / "assets" / "reach"


def _env(layout=DEFAULT_LAYOUT):
    env = sim.load("pack_buffer3", 0, specs=[BoxSpec(0, (1, 1, 1))], layout=layout)
    env.reset()
    return env


@pytest.fixture(scope="module")
def hard_map():
    return collision_reach_map(_env(), DEFAULT_LAYOUT, 3, columns=HARD_COLUMNS)


def test_hard_columns_and_slots_reachable_but_the_known_corner_cells(hard_map):
    # any cell newly unreachable (a layout, gripper or arm change) fails here
    # (reach_map.KNOWN_UNREACHABLE: none)
    assert set(hard_map["unreachable_cells"]) <= set(KNOWN_UNREACHABLE)
    assert hard_map["unreachable_slots"] == []


def test_whole_bin_hard_columns_reachable_but_the_kept_out_cells():
    layout = layout_for("whole")
    rmap = collision_reach_map(_env(layout), layout, 3, columns=WHOLE_HARD_COLUMNS)
    assert set(rmap["unreachable_cells"]) <= set(KNOWN_UNREACHABLE)
    # the fillers' cells are kept out, the layers above them reachable
    kept = {f"{i},{i},{k}" for i in (0, 1) for k in (0, 1)}
    assert kept <= set(rmap["kept_out_cells"])
    assert all(rmap["cells"][f"{i},{j},{k}"]["reachable"] for i, j in [(0, 0), (1, 1)]
               for k in range(2, 10))  # fmt: skip


def test_whole_bin_corner_cells_are_unreachable_without_their_filler():
    # the keep-out is what the reach says: without it the near-corner cells fail
    bare = dataclasses.replace(layout_for("whole"), keep_out=())
    rmap = collision_reach_map(_env(bare), bare, 3, columns=[(0, 0), (1, 1)])
    assert {"0,0,0", "0,0,1", "1,1,0", "1,1,1"} <= set(rmap["unreachable_cells"])


@pytest.mark.parametrize("name", sorted(BINS))
def test_shipped_map_matches_the_layout(name):
    shipped = json.loads((ASSETS / name / "reach_map.json").read_text())
    layout = layout_for(name)
    assert shipped["layout"] == json.loads(json.dumps(dataclasses.asdict(layout)))
    assert shipped["unreachable_cells"] == sorted(KNOWN_UNREACHABLE)
    assert len(shipped["kept_out_cells"]) == BINS[name].kept_out_cells


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(BINS))
def test_every_cell_and_slot_the_grid_may_choose_is_reachable(name):
    layout = layout_for(name)
    rmap = collision_reach_map(_env(layout), layout, 3)
    nx, ny, nz = layout.grid
    assert len(rmap["cells"]) == nx * ny * nz
    assert set(rmap["unreachable_cells"]) <= set(KNOWN_UNREACHABLE)
    assert len(rmap["kept_out_cells"]) == BINS[name].kept_out_cells
    assert rmap["unreachable_slots"] == []


def test_map_writes_json_and_png(hard_map, tmp_path):
    js, png = write_reach_map(hard_map, tmp_path)
    back = json.loads(js.read_text())
    assert back["schema"] == "step-sim.reach/1" and back["cells"] == hard_map["cells"]
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_map_flags_a_bin_the_arm_cannot_serve():
    # the bin pushed 0.5 m farther out: its far columns are beyond the 1.65 m reach
    far = dataclasses.replace(DEFAULT_LAYOUT, bin_origin=(1.0, -0.56, 0.02))
    rmap = collision_reach_map(_env(far), far, 3, columns=[(9, 0)])
    assert {f"9,0,{k}" for k in range(10)} <= set(rmap["unreachable_cells"])

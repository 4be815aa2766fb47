"""A record as a glTF scene: loaded back, it holds one box per placement with its volume."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from step_sim.cli import main
from step_sim.packing import PackingEnv, write_record
from step_sim.packing.baselines import ReorientSpacePolicy
from step_sim.packing.export_gltf import CELL_M, SURFACE_SHADE, export_glb, record_scene


@pytest.fixture(scope="module")
def record():
    env = PackingEnv(buffer_size=3)
    obs, _ = env.reset(seed=5)
    pol, done = ReorientSpacePolicy(), False
    while not done:
        obs, _, term, trunc, _ = env.step(pol.act(env, obs, None))
        done = term or trunc
    return env.record("reorient-space", [1.0, 0.0])


def _boxes(scene) -> dict:
    return {name: g for name, g in scene.geometry.items() if name.startswith("item-")}


def test_the_glb_loads_back_with_every_box_and_its_volume(tmp_path, record):
    path = export_glb(record, tmp_path / "bin.glb")
    scene = trimesh.load(path)
    boxes = _boxes(scene)
    assert len(boxes) == len(record["placements"])
    want = sum(np.prod(p["size"]) for p in record["placements"]) * CELL_M**3
    got = sum(scene.geometry[n].volume for n in boxes)
    assert got == pytest.approx(want, rel=1e-6)
    # every box lies inside the bin
    lo, hi = scene.bounds
    assert lo[2] >= -0.01 and np.all(hi <= np.asarray(record["bin_size"]) * CELL_M + 1e-6)


def test_colour_follows_face_and_surface(record):
    scene = record_scene(record)
    p = record["placements"][0]
    item = next(it for it in record["items"] if it["id"] == p["item"])
    rgba = scene.geometry[f"item-{p['item']}"].visual.face_colors[0]
    from step_sim.packing.render import FACE_COLORS

    base = np.array([int(FACE_COLORS[p["face"]][i : i + 2], 16) for i in (1, 3, 5)])
    shade = SURFACE_SHADE[item["surfaces"][p["face"]]]
    assert np.allclose(rgba[:3], np.clip(base * shade, 0, 255), atol=1)


def test_settled_poses_move_the_boxes(record):
    p = record["placements"][0]
    moved = {
        **record,
        "sim": {"cell_m": 0.08, "final_poses": {str(p["item"]): [1, 2, 3, 1, 0, 0, 0]}},
    }
    placed = record_scene(record).graph[f"item-{p['item']}"][0]
    settled = record_scene(moved).graph[f"item-{p['item']}"][0]
    assert np.allclose(settled[:3, 3], [1, 2, 3]) and not np.allclose(placed[:3, 3], [1, 2, 3])


def test_the_command_validates_and_refuses_bad_input(tmp_path, record, capsys):
    rec = tmp_path / "r.json"
    write_record(rec, [record])
    assert main(["export", str(rec), "--out", str(tmp_path / "b.glb")]) == 0
    assert (tmp_path / "b.glb").read_bytes()[:4] == b"glTF"
    assert main(["export", str(rec), "--out", str(tmp_path / "b.obj")]) == 2
    assert main(["export", str(rec), "--out", str(tmp_path / "c.glb"), "--episode", "3"]) == 2
    assert "allowed: 0..0" in capsys.readouterr().err

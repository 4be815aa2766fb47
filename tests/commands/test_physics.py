"""`step-sim episode --sim` (and the demo) through the shared physics command helpers."""

import json

import pytest

from step_sim.cli import main
from step_sim.packing import load_records

STEM = "top-face-space-pack_buffer3-s3-"
"""The records' stem up to the hash of the inputs (``-<hash>-sim``)."""


def _stem(out) -> str:
    (path,) = out.glob(f"{STEM}*-sim.json")
    return path.stem


def _episode(out, *extra):
    argv = ["episode", "--sim", "--task", "pack_buffer3", "--policy", "top-face-space"]
    return main([*argv, "--seed", "3", "--max-items", "1", "--out", str(out), *extra])


def test_episode_sim_prints_each_action_and_writes_record_and_metrics(tmp_path, capsys):
    assert _episode(tmp_path) == 0
    out = capsys.readouterr().out
    stem = _stem(tmp_path)
    (rec,) = load_records(tmp_path / f"{stem}.json")
    (action,) = rec["sim"]["actions"]
    assert f"item {action['item']:3d} {action['face']:5s} L{action['level']} -> " in out
    metrics = json.loads((tmp_path / f"{stem}-metrics.json").read_text())
    assert metrics["actions"] == 1 and metrics["outcomes"][action["outcome"]] == 1
    assert metrics["stopped"] and metrics["render"] is None
    # the episode's own output folder validates: the metrics file names its schema
    assert metrics["schema"] == "step-sim.episode-metrics/1"
    assert main(["validate", str(tmp_path)]) == 0


def test_an_unwritable_video_fails_before_the_episode(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert _episode(tmp_path, "--video", str(blocker / "v.mp4")) == 2
    assert "--video" in capsys.readouterr().err
    assert not list(tmp_path.glob("*.json"))


@pytest.mark.slow
def test_episode_video_is_640x480_with_its_render_cost(tmp_path):
    import imageio.v3 as iio

    video = tmp_path / "ep.mp4"
    assert _episode(tmp_path, "--video", str(video)) == 0
    metrics = json.loads((tmp_path / f"{_stem(tmp_path)}-metrics.json").read_text())
    assert metrics["render"]["frames"] > 0 and metrics["render"]["render_s"] > 0
    frame = iio.imread(video, index=0)
    assert frame.shape == (480, 640, 3)
    assert not list(tmp_path.glob(".*part*"))  # moved into place

"""Headless rendering, named cameras, mp4 writing and the render CLI."""

from __future__ import annotations

import json

import numpy as np
import pytest

from step_sim import sim
from step_sim.errors import UnknownNameError
from step_sim.sim.boxes import FACES, BoxSpec


@pytest.fixture(scope="module")
def env():
    e = sim.load(
        "pack_buffer3", specs=[BoxSpec(i, (2, 3, 2), dict.fromkeys(FACES, i % 3)) for i in range(4)]
    )
    e.reset()
    return e


def _render_or_skip(physics, camera, w=160, h=120):
    from step_sim.errors import ConfigError
    from step_sim.sim.render import render_frame

    try:
        return render_frame(physics, camera, w, h)
    except ConfigError as exc:  # pragma: no cover - depends on the host's GL stack
        if "rendering failed" in str(exc):
            pytest.skip(f"no headless GL here: {exc}")
        raise


@pytest.mark.parametrize("camera", ["overview", "bin_top", "gripper"])
def test_named_cameras_render(env, camera: str) -> None:
    img = _render_or_skip(env.physics, camera)
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5  # not a blank frame


def test_unknown_camera_lists_cameras(env) -> None:
    from step_sim.sim.render import render_frame

    with pytest.raises(UnknownNameError, match="overview"):
        render_frame(env.physics, "side", 64, 48)


def test_render_cli_writes_mp4(tmp_path, capsys, env) -> None:
    _render_or_skip(env.physics, "overview")
    from step_sim.cli import main

    out = tmp_path / "cell.mp4"
    rc = main(
        [
            "render",
            "--task",
            "pack_buffer1",
            "--seconds",
            "0.3",
            "--fps",
            "10",
            "--width",
            "160",
            "--height",
            "120",
            "--boxes",
            "2",
            "--out",
            str(out),
        ]
    )
    assert rc == 0 and out.stat().st_size > 1000
    info = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert info["frames"] == 4  # t = 0, 0.1, 0.2, 0.3 s

    import imageio.v2 as imageio

    frames = [f for f in imageio.get_reader(str(out))]  # list() trips on nframes=inf
    assert len(frames) == 4 and frames[0].shape == (120, 160, 3)


def test_render_cli_rejects_bad_task(tmp_path, capsys) -> None:
    from step_sim.cli import main

    assert (
        main(["render", "--task", "nope", "--seconds", "1", "--out", str(tmp_path / "x.mp4")]) == 2
    )
    assert "pack_buffer3" in capsys.readouterr().err


def test_a_failed_recording_leaves_no_file_at_the_final_path(tmp_path) -> None:
    """Issue 31 row 15: the video writer moved a partial file into place on failure."""
    from step_sim.sim.render import VideoWriter

    out = tmp_path / "v.mp4"
    with pytest.raises(RuntimeError, match="render failed"):
        with VideoWriter(out, fps=10) as video:
            video.add(np.zeros((64, 64, 3), np.uint8))
            raise RuntimeError("render failed")
    assert not out.exists() and not list(tmp_path.iterdir())
    with VideoWriter(out, fps=10) as video:  # a clean exit still moves it into place
        video.add(np.zeros((64, 64, 3), np.uint8))
    assert out.exists() and [p.name for p in tmp_path.iterdir()] == ["v.mp4"]


def test_a_view_can_hide_the_arm_and_drop_shadows(env) -> None:
    from step_sim.sim.render import ARM_GROUP, render_frame

    physics = env.physics
    full = _render_or_skip(physics, "overview")
    cast = physics.model.light_castshadow.copy()
    bare = render_frame(physics, "overview", 160, 120, hide_arm=True, shadows=False)
    assert bare.shape == full.shape and not np.array_equal(bare, full)
    np.testing.assert_array_equal(physics.model.light_castshadow, cast)  # restored
    assert ARM_GROUP in set(physics.model.geom_group.tolist())


def test_render_quality_is_applied_before_the_next_frame() -> None:
    from step_sim.sim.render import FAST_QUALITY, render_frame, set_quality

    e = sim.load("pack_buffer1", specs=[BoxSpec(0, (2, 2, 2), dict.fromkeys(FACES, 0))])
    e.reset()
    _render_or_skip(e.physics, "overview")
    set_quality(e.physics, FAST_QUALITY)
    m = e.physics.model
    assert m.vis.quality.offsamples == 0 and not m.light_castshadow.any()
    assert float(m.mat_reflectance.max()) == 0.0
    assert render_frame(e.physics, "overview", 160, 120).std() > 5  # a new context renders


def test_a_video_without_frames_leaves_no_file(tmp_path) -> None:
    from step_sim.sim.render import VideoWriter

    w = VideoWriter(tmp_path / "empty.mp4", fps=5)
    w.close()
    assert not (tmp_path / "empty.mp4").exists() and not list(tmp_path.iterdir())

"""Headless rendering (EGL by default) and mp4 writing; the episode runner's video API.

Cameras by short name: ``overview`` (whole cell), ``bin_top`` (top-down on the bin),
``gripper`` (on the plate, looking along the approach direction).
Usage::

    with VideoWriter("out.mp4", fps=20) as video:
        for ...:
            task.step(physics, n)
            video.add(render_frame(physics, "overview", 640, 480))
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError, unknown_name

CAMERAS = ("overview", "bin_top", "gripper")


def camera_id(physics, camera: str) -> int:
    """Model camera id of a short camera name (entity prefixes are ignored)."""
    if camera not in CAMERAS:
        raise unknown_name("camera", camera, CAMERAS)
    for i in range(physics.model.ncam):
        full = physics.model.id2name(i, "camera")
        if full == camera or full.endswith("/" + camera):
            return i
    raise unknown_name(
        "camera", camera, [physics.model.id2name(i, "camera") for i in range(physics.model.ncam)]
    )


def render_frame(
    physics, camera: str = "overview", width: int = 640, height: int = 480
) -> np.ndarray:
    """(height, width, 3) uint8 RGB image from a named camera."""
    if width <= 0 or height <= 0:
        raise ConfigError(f"image size must be positive, got {width}x{height}")
    cam = camera_id(physics, camera)
    try:
        return physics.render(height=height, width=width, camera_id=cam)
    except (RuntimeError, ImportError, OSError) as exc:  # no usable GL backend on this host
        backend = os.environ.get("MUJOCO_GL", "auto")
        raise ConfigError(
            f"rendering failed with MUJOCO_GL={backend!r} ({exc}); "
            "allowed backends: egl (headless GPU/Mesa), osmesa (software), glfw (display)"
        ) from exc


class VideoWriter:
    """mp4 (H.264 via imageio-ffmpeg) writer; frames are (H, W, 3) uint8.

    ffmpeg writes ``.<name>.part.mp4`` beside ``path``; :meth:`close` renames it onto
    ``path`` once the file is complete, so a killed run never leaves a torn video there
    (the same rule as :mod:`step_sim.files`). As a context manager, a block that raises
    calls :meth:`abort` instead: the partial file is removed, ``path`` untouched.
    """

    def __init__(self, path: str | Path, fps: float = 20.0) -> None:
        import imageio.v2 as imageio  # lazy: only the render paths need ffmpeg

        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._part = self.path.with_name(f".{self.path.stem}.part{self.path.suffix}")
        self.frames = 0
        self._writer = imageio.get_writer(
            str(self._part), fps=fps, codec="libx264", quality=7, macro_block_size=8
        )

    def add(self, frame: np.ndarray) -> None:
        self._writer.append_data(np.asarray(frame, np.uint8))
        self.frames += 1

    def close(self) -> None:
        if self._writer is None:
            return
        self._writer.close()
        self._writer = None
        os.replace(self._part, self.path)

    def __enter__(self) -> VideoWriter:
        return self

    def abort(self) -> None:
        """Stop writing and remove the partial file; ``path`` is left as it was."""
        if self._writer is None:
            return
        try:
            self._writer.close()
        except Exception:  # the encoder may be what failed: the file is dropped anyway
            pass
        self._writer = None
        self._part.unlink(missing_ok=True)

    def __exit__(self, exc_type, *exc) -> None:
        if exc_type is None:
            self.close()
        else:  # a failed recording never lands at the final path
            self.abort()

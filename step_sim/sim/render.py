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
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError, unknown_name

CAMERAS = ("overview", "bin_top", "gripper")
ARM_GROUP = 2
"""Geom group of the arm's and the gripper's visual geoms (assets/irb2600, the gripper
MJCF); boxes are group 0. A view may hide it (the top-down bin view looks past the arm)."""


@dataclass(frozen=True)
class RenderQuality:
    """Offscreen render settings. Visual only: no physics quantity reads them.

    Measured on a loaded pack_buffer3 cell at 640 x 480, software EGL (llvmpipe) on this
    project's 2-core machine, one run each: the model's own settings (4 samples, a 4096
    shadow map, the floor's mirror pass) 88.7 ms a frame; multisampling off 44.5 ms; with
    a 1024 shadow map as well 28.3 ms; without shadows 16.6 ms; without the mirror pass
    too 10.7 ms. The shadow pass, not its map size, is the cost (512 and 256 cost as much
    as 1024). ``step-sim bench physics`` reprices both presets on every run."""

    offsamples: int | None = 0
    """Multisample buffer samples (None: the model's ``visual/quality offsamples``, 4)."""
    shadows: bool = False
    """Keep the lights' shadows (the boxes on the belt and in the bin stay readable
    without them; the top-down bin view shows the stack's heights)."""
    reflections: bool = False
    """Keep the materials' reflectance (the floor's mirror pass renders the scene twice)."""


MODEL_QUALITY = RenderQuality(offsamples=None, shadows=True, reflections=True)
"""The cell model's own settings (the legacy video)."""
FAST_QUALITY = RenderQuality()
"""The video preset."""


def set_quality(physics, quality: RenderQuality) -> None:
    """Apply ``quality`` to ``physics``'s model before it renders (an existing GL context
    is freed, so the next frame builds one with these buffers). It only lowers settings:
    a model rendered at a preset keeps it."""
    m = physics.model.ptr
    if quality.offsamples is not None:
        m.vis.quality.offsamples = int(quality.offsamples)
    if not quality.shadows:
        m.light_castshadow[:] = 0
    if not quality.reflections:
        m.mat_reflectance[:] = 0.0
    if getattr(physics, "_contexts", None) is not None:
        physics._free_rendering_contexts()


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
    physics,
    camera: str = "overview",
    width: int = 640,
    height: int = 480,
    hide_arm: bool = False,
    shadows: bool = True,
) -> np.ndarray:
    """(height, width, 3) uint8 RGB image from a named camera. ``hide_arm``: without the
    arm's and gripper's visual geoms (:data:`ARM_GROUP`); ``shadows`` False: no light
    casts a shadow in this frame (the model is restored after it)."""
    if width <= 0 or height <= 0:
        raise ConfigError(f"image size must be positive, got {width}x{height}")
    cam = camera_id(physics, camera)
    option = None
    if hide_arm:
        from dm_control.mujoco import wrapper

        option = wrapper.MjvOption()
        option.geomgroup[ARM_GROUP] = 0
    cast = physics.model.ptr.light_castshadow
    saved = None if shadows else cast.copy()
    try:
        if saved is not None:
            cast[:] = 0
        return physics.render(height=height, width=width, camera_id=cam, scene_option=option)
    except (RuntimeError, ImportError, OSError) as exc:  # no usable GL backend on this host
        backend = os.environ.get("MUJOCO_GL", "auto")
        raise ConfigError(
            f"rendering failed with MUJOCO_GL={backend!r} ({exc}); "
            "allowed backends: egl (headless GPU/Mesa), osmesa (software), glfw (display)"
        ) from exc
    finally:
        if saved is not None:
            cast[:] = saved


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
        """Finish the file and move it onto ``path``; with no frame written there is no
        video, and nothing is put at ``path``."""
        if self._writer is None:
            return
        if self.frames == 0:
            self.abort()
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

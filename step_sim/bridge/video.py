"""The mp4 of a physics episode: the overview camera every ``1 / fps`` s of control steps
and, beside it, a top-down view into the bin with the arm hidden (the bin's near wall and
the arm hide the packed boxes from the overview), with a caption per action (item, face,
speed level while it runs; measured seconds and outcome once it ended), and what the
rendering cost in wall time.

``sim.render.VideoWriter`` writes beside the target under a temporary name and moves the
file into place when the episode ends, so a reader never sees a truncated video.
"""

from __future__ import annotations

import functools
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from step_sim.sim.render import FAST_QUALITY, MODEL_QUALITY, RenderQuality

VIDEO_SIZE = (640, 480)
"""Frame width and height (px)."""
VIDEO_FPS = 6
"""Frames per simulated second. Software EGL on this project's shared 2-core machine took
0.59 s per captioned, encoded 640 x 480 frame in `step-sim demo` (264 frames at 10 fps:
155 s of 174 s wall) and 0.94-1.0 s per rendered and captioned frame in `step-sim bench
physics` (both with other jobs on the cores), so rendering dominates an episode with video;
6 fps keeps the arm's moves readable at 60 % of the 10 fps cost. ``render_s`` reports each
run's own figure."""


BIN_PANEL_WIDTH = 320
"""Width (px) of the top-down bin view beside the overview; the bin (0.92 x 1.12 m) stands
upright in it, at the overview's height."""


@dataclass(frozen=True)
class VideoStyle:
    """How an episode's frames are rendered (visual only)."""

    quality: RenderQuality = FAST_QUALITY
    """Offscreen render settings (``sim.render.RenderQuality``)."""
    bin_panel: bool = True
    """Add the top-down bin view (``bin_top``, arm hidden, no shadows) right of the
    overview: frames are (640 + :data:`BIN_PANEL_WIDTH`) x 480."""

    def frame_size(self, size=VIDEO_SIZE) -> list[int]:
        """[width, height] of this style's frames around an overview of ``size``."""
        w, h = size
        return [w + (BIN_PANEL_WIDTH if self.bin_panel else 0), h]


VIDEO_STYLE = VideoStyle()
"""The default: fast settings and the bin view."""
LEGACY_STYLE = VideoStyle(quality=MODEL_QUALITY, bin_panel=False)
"""The video before the fast cell: the overview alone at the model's settings."""


def compose_frame(physics, style: VideoStyle, size=VIDEO_SIZE) -> np.ndarray:
    """One uncaptioned frame of ``style``: the overview at ``size``, and the bin view."""
    from step_sim.sim.render import render_frame

    w, h = size
    frame = render_frame(physics, camera="overview", width=w, height=h)
    if not style.bin_panel:
        return frame
    panel = render_frame(physics, "bin_top", BIN_PANEL_WIDTH, h, hide_arm=True, shadows=False)
    return np.concatenate([frame, panel], axis=1)


@functools.cache
def _font(size: int):
    """PIL's default font at ``size`` px, loaded once (every frame is captioned)."""
    from PIL import ImageFont

    return ImageFont.load_default(size=size)


def overlay(frame: np.ndarray, lines: list[str]) -> np.ndarray:
    """``frame`` with ``lines`` of text on a dark band along its top edge."""
    from PIL import Image, ImageDraw

    img = Image.fromarray(np.asarray(frame, np.uint8))
    draw = ImageDraw.Draw(img, "RGBA")
    font = _font(max(12, img.height // 30))
    line_h = int(font.size * 1.3)
    draw.rectangle([0, 0, img.width, 8 + line_h * len(lines)], fill=(0, 0, 0, 150))
    for i, text in enumerate(lines):
        draw.text((8, 4 + i * line_h), text, fill=(255, 255, 255, 255), font=font)
    return np.asarray(img)


class EpisodeVideo:
    """Hooks the cell's control steps (``cell.on_step``) and records captioned frames."""

    def __init__(
        self,
        path: Path,
        cell,
        physics,
        fps: int = VIDEO_FPS,
        size=VIDEO_SIZE,
        style: VideoStyle = VIDEO_STYLE,
    ):
        from step_sim.sim.render import VideoWriter, set_quality

        self.path = Path(path)
        self._physics, self.style = physics, style
        set_quality(physics, style.quality)
        self.writer = VideoWriter(self.path, fps)
        self.every = max(1, int(round(1.0 / (fps * cell.control_dt))))
        self.size, self.k = size, 0
        self.render_s = 0.0
        """Wall seconds spent rendering, captioning and encoding frames."""
        self.current = ""
        self.last = ""
        cell.on_step = self.step

    @property
    def frames(self) -> int:
        return self.writer.frames

    def start_action(self, item: int, face: str, level: int) -> None:
        """Caption the action now running."""
        self.current = f"item {item}  face {face}  level {level}"

    def end_action(self, item: int, face: str, level: int, measured_s: float, outcome) -> None:
        """Caption the action that just ended (shown until the next one ends)."""
        value = getattr(outcome, "value", outcome)
        self.last = f"item {item} {face} L{level}: {measured_s:.2f} s, {value}"
        self.current = "belt advancing"

    def step(self) -> None:
        self.k += 1
        if self.k % self.every == 0:
            t0 = time.perf_counter()
            frame = compose_frame(self._physics, self.style, self.size)
            lines = [f"t {float(self._physics.data.time):6.1f} s   {self.current}"]
            if self.last:
                lines.append(f"last: {self.last}")
            self.writer.add(overlay(frame, lines))
            self.render_s += time.perf_counter() - t0

    def close(self) -> None:
        """Finish the file and move it into place (also after a failed episode)."""
        t0 = time.perf_counter()
        self.writer.close()
        self.render_s += time.perf_counter() - t0

    def stats(self) -> dict:
        return {
            "path": str(self.path),
            "frames": self.frames,
            "size": self.style.frame_size(self.size),
            "render_s": round(self.render_s, 2),
        }

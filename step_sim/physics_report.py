"""What a physics episode reports besides its record: the metrics summary printed and
written beside it, and the mp4 recorder hooked to the cell's control steps."""

from __future__ import annotations

from pathlib import Path

import numpy as np


def physics_metrics(rec: dict) -> dict:
    """Summary of a physics episode record."""
    acts = rec["sim"]["actions"]
    tot = np.array([a["total_s"] for a in acts], float)
    released = [a for a in acts if a["status"].startswith("placed")]
    return {
        "policy": rec["policy"],
        "task": rec["sim"]["task"],
        "items_placed": sum(1 for a in acts if a["status"].startswith("placed")),
        "items": len(acts),
        "utilization_pct": round(100 * float(rec["utilization"]), 2),
        "total_time_s": round(float(tot.sum()), 2),
        "time_per_item_s": round(float(tot.mean()), 2) if len(tot) else 0.0,
        "retries": int(sum(a["retries"] for a in acts)),
        "fallen": rec["sim"]["fallen"],
        "tipped": rec["sim"]["tipped"],
        "failed": rec["sim"]["failed"],
        "placed_on_target": sum(1 for a in acts if a["status"] == "placed"),
        "obstacles": rec["sim"].get("obstacles", 0),
        "outside_bin": rec["sim"].get("outside_bin", 0),
        "disturbed": len(rec["sim"].get("disturbed", [])),
        "max_settle_mm": round(max((a["settle_mm"] for a in released), default=0.0), 1),
        "max_tilt_deg": round(max((a["tilt_deg"] for a in released), default=0.0), 1),
        "mean_settle_mm": round(float(np.mean([a["settle_mm"] for a in released])), 1)
        if released
        else 0.0,
        "faces": rec["sim"].get("faces")
        or {
            f: sum(1 for p in rec["placements"] if p["face"] == f)
            for f in ("top", "front", "back", "left", "right")
        },
        "wall_s": rec["sim"]["wall_s"],
        "sim_s": rec["sim"]["sim_s"],
    }


class EpisodeVideo:
    """Renders the overview camera every ``1 / fps`` s of control steps into an mp4."""

    # software EGL renders ~0.4 s per 480x360 frame on these CPUs: 10 fps keeps an
    # episode's video at ~4 s of rendering per simulated second
    def __init__(self, path: Path, cell, physics, fps: int = 10, size=(480, 360)):
        from step_sim.sim.render import VideoWriter, render_frame

        self._render, self._physics = render_frame, physics
        self.writer = VideoWriter(str(path), fps)
        self.every = max(1, int(round(1.0 / (fps * cell.control_dt))))
        self.size, self.k = size, 0
        cell.on_step = self.step

    def step(self) -> None:
        self.k += 1
        if self.k % self.every == 0:
            w, h = self.size
            self.writer.add(self._render(self._physics, camera="overview", width=w, height=h))

    def close(self) -> None:
        self.writer.close()


def episode_video(args, cell, physics) -> EpisodeVideo | None:
    if getattr(args, "video", None) is None:
        return None
    path = Path(args.video)
    path.parent.mkdir(parents=True, exist_ok=True)
    return EpisodeVideo(path, cell, physics)

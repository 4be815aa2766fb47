"""`step-sim bench physics`: one closed-loop episode (no video) and where its wall time goes.

Reports closed-loop actions per wall minute, the real-time factor (simulated seconds /
wall seconds of the loop), and the share of the loop's wall time in IK (``IKSolver.solve``; ``ik_free``: the free moves' multi-seed
``solve_multi``, which does not go through ``solve``),
collision checks (``PhysicsCell.arm_collides``), trajectory timing (``Mover.trajectory``),
physics stepping (``PackingTask.step``: MuJoCo steps, seal model, belt), the servo
step around it (``PhysicsCell.step`` less stepping), the grasp monitor
(``Mover._check``) and policy decisions; the rest (grid env, executor bookkeeping) is ``other``. The timers wrap those
methods in this process only and are removed afterwards. Rendering is not part of the run
(no video); it is measured after it on the final state (``render_s_per_frame``: rendered and
captioned at the video's 640 x 480, encoding excluded), and ``render_share_with_video`` is the share it would have taken at
the video's frame rate.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator

TIMED = {
    "ik": ("step_sim.control.ik", "IKSolver", "solve"),
    "ik_free": ("step_sim.control.ik", "IKSolver", "solve_multi"),
    "collision": ("step_sim.control.physics_cell", "PhysicsCell", "arm_collides"),
    "trajectory": ("step_sim.control.motion", "Mover", "trajectory"),
    "stepping": ("step_sim.sim.task", "PackingTask", "step"),
    "cell_step": ("step_sim.control.physics_cell", "PhysicsCell", "step"),
    "monitor": ("step_sim.control.motion", "Mover", "_check"),
}
"""Share name -> (module, class, method) whose wall time is summed. ``cell_step`` (one
servo step) contains ``stepping``; its own part is reported as ``servo``."""
RENDER_FRAMES = 20
"""Frames rendered after the run to price rendering."""


@contextlib.contextmanager
def timers(totals: dict[str, float]) -> Iterator[None]:
    """Wrap the :data:`TIMED` methods so that their wall seconds add up in ``totals``."""
    import importlib

    saved = []
    for name, (mod, cls_name, meth) in TIMED.items():
        cls = getattr(importlib.import_module(mod), cls_name)
        orig = getattr(cls, meth)
        saved.append((cls, meth, orig))
        totals[name] = 0.0

        def timed(*a, _orig=orig, _name=name, **kw):
            t0 = time.perf_counter()
            try:
                return _orig(*a, **kw)
            finally:
                totals[_name] += time.perf_counter() - t0

        setattr(cls, meth, timed)
    try:
        yield
    finally:
        for cls, meth, orig in saved:
            setattr(cls, meth, orig)


def run(args) -> dict:
    from step_sim.bridge.closed_loop import run_closed_loop
    from step_sim.bridge.video import VIDEO_FPS, VIDEO_SIZE
    from step_sim.episodes import EpisodeSpec

    spec = EpisodeSpec(
        policy="reorient-space",
        task="pack_buffer3",
        seed=args.seed,
        max_items=3 if args.quick else None,
    )
    episode = spec.build()
    totals: dict[str, float] = {}
    act = episode.policy.act

    def timed_act(*a, **kw):
        t0 = time.perf_counter()
        try:
            return act(*a, **kw)
        finally:
            totals["policy"] += time.perf_counter() - t0

    episode.policy.act = timed_act
    with timers(totals):
        totals["policy"] = 0.0
        result = run_closed_loop(episode)
    rec, loop_s = result.record, result.timings["loop"]
    totals["servo"] = totals.pop("cell_step") - totals["stepping"]
    shares = {k: round(v / loop_s, 4) for k, v in totals.items()}
    shares["other"] = round(max(0.0, 1.0 - sum(totals.values()) / loop_s), 4)
    render_s = _render_cost(result.cell_env.physics, VIDEO_SIZE)
    frames = rec["sim"]["sim_s"] * VIDEO_FPS
    n = len(rec["sim"]["actions"])
    return {
        "bench": "physics",
        "policy": spec.policy,
        "task": spec.task,
        "seed": spec.seed,
        "actions": n,
        "on_target": rec["sim"]["outcomes"]["placed"],
        "stopped": rec["sim"]["stopped"],
        "build_s": round(result.timings["build"], 2),
        "loop_wall_s": round(loop_s, 2),
        "sim_s": rec["sim"]["sim_s"],
        "actions_per_wall_min": round(60 * n / loop_s, 2),
        "real_time_factor": round(rec["sim"]["sim_s"] / loop_s, 3),
        "seconds": {k: round(v, 2) for k, v in totals.items()},
        "shares": shares,
        "render_s_per_frame": None if render_s is None else round(render_s, 4),
        "render_share_with_video": None
        if render_s is None
        else round(frames * render_s / (loop_s + frames * render_s), 4),
        "video_fps": VIDEO_FPS,
        "video_size": list(VIDEO_SIZE),
    }


def _render_cost(physics, size) -> float | None:
    """Wall seconds per captioned 640 x 480 overview frame (None: no GL backend)."""
    from step_sim.bridge.video import overlay
    from step_sim.errors import ConfigError
    from step_sim.sim.render import render_frame

    w, h = size
    try:
        render_frame(physics, "overview", w, h)  # warm-up (context creation)
    except ConfigError:
        return None
    t0 = time.perf_counter()
    for _ in range(RENDER_FRAMES):
        overlay(render_frame(physics, "overview", w, h), ["bench", "bench"])
    return (time.perf_counter() - t0) / RENDER_FRAMES

"""`step-sim bench physics`: the bench's closed-loop episode (no video) with the legacy hot
paths and with the fast ones, in one run, and where each one's wall time goes.

Each row reports closed-loop actions per wall minute, the real-time factor (simulated
seconds / wall seconds of the loop), MuJoCo's own step time on the episode's data and the
stepping real-time factor it gives, and the exclusive share of the loop's wall time in IK
(``IKSolver.solve``; ``ik_free``: the free moves' multi-seed ``solve_multi``), collision
checks (``PhysicsCell.arm_collides``), trajectory timing (``Mover.trajectory``), the
task's stepping (``PackingTask.step``: MuJoCo steps, seal model, belt), the servo step
around it (``PhysicsCell.step``), the fused tracking loop (``PhysicsCell.track``), the
grasp monitor (``Mover._check``) and policy decisions; the rest (grid env, executor
bookkeeping) is ``other``. The timers wrap those methods in this process only and are
removed afterwards. Both rows must play the same episode (``same_episode``: the records
agree but for wall-clock keys), every round. Rendering is not part of the runs; it is
priced after them on the fast episode's final state, per captioned frame (encoding
excluded), for the legacy video (overview at the model's render settings), the fast
overview alone and the fast video (overview and bin view), and
``episode_with_video_wall_s`` adds the video's frames to each row's loop.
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
    "servo": ("step_sim.control.physics_cell", "PhysicsCell", "step"),
    "track": ("step_sim.control.physics_cell", "PhysicsCell", "track"),
    "monitor": ("step_sim.control.motion", "Mover", "_check"),
}
"""Share name -> (module, class, method) whose wall time is summed, exclusive of the
timed calls inside it: ``servo`` (one ``PhysicsCell.step``) is its own part without the
task's ``stepping`` it calls, ``track`` (the fused loop of ``CellPaths.fused_steps``:
servo, seal, belt and MuJoCo steps in one loop) without the grasp monitor it calls."""
RENDER_FRAMES = 20
"""Frames rendered after the run to price rendering."""


@contextlib.contextmanager
def timers(totals: dict[str, float]) -> Iterator[None]:
    """Wrap the :data:`TIMED` methods so that their exclusive wall seconds add up in
    ``totals`` (a timed call inside another is taken out of the outer one's figure)."""
    import importlib

    saved = []
    inner = [0.0]  # per open timed call: seconds spent in timed calls inside it
    for name, (mod, cls_name, meth) in TIMED.items():
        cls = getattr(importlib.import_module(mod), cls_name)
        orig = getattr(cls, meth)
        saved.append((cls, meth, orig))
        totals[name] = 0.0

        def timed(*a, _orig=orig, _name=name, **kw):
            inner.append(0.0)
            t0 = time.perf_counter()
            try:
                return _orig(*a, **kw)
            finally:
                spent = time.perf_counter() - t0
                totals[_name] += spent - inner.pop()
                inner[-1] += spent

        setattr(cls, meth, timed)
    try:
        yield
    finally:
        for cls, meth, orig in saved:
            setattr(cls, meth, orig)


ROUNDS = 3
"""Rounds of the full bench: each plays the episode with the legacy paths and with the
fast ones (alternating which goes first), so both rows see the same machine load; each
row reports its median round."""


def _episode_row(spec, paths) -> tuple[dict, dict, object]:
    """One closed-loop episode with ``paths``: its figures, its record and its
    ``PhysicsEpisode`` (which owns the physics)."""
    from step_sim.bridge.closed_loop import run_closed_loop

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
        result = run_closed_loop(episode, paths=paths)
    rec, loop_s = result.record, result.timings["loop"]
    import mujoco

    # MuJoCo's own step timer on the episode's data (planning runs on other data)
    step_timer = result.cell_env.physics.data.ptr.timer[int(mujoco.mjtTimer.mjTIMER_STEP)]
    mujoco_s = float(step_timer.duration)
    shares = {k: round(v / loop_s, 4) for k, v in totals.items()}
    shares["other"] = round(max(0.0, 1.0 - sum(totals.values()) / loop_s), 4)
    n = len(rec["sim"]["actions"])
    row = {
        "actions": n,
        "on_target": rec["sim"]["outcomes"]["placed"],
        "stopped": rec["sim"]["stopped"],
        "build_s": round(result.timings["build"], 2),
        "loop_wall_s": round(loop_s, 2),
        "sim_s": rec["sim"]["sim_s"],
        "actions_per_wall_min": round(60 * n / loop_s, 2),
        "real_time_factor": round(rec["sim"]["sim_s"] / loop_s, 3),
        "mujoco_step_s": round(mujoco_s, 2),
        "stepping_real_time_factor": round(rec["sim"]["sim_s"] / mujoco_s, 2) if mujoco_s else None,
        "seconds": {k: round(v, 2) for k, v in totals.items()},
        "shares": shares,
    }
    return row, rec, result


def _median_row(rows: list[dict]) -> dict:
    """The row of the median loop wall time (the round, not a mix of rounds)."""
    return sorted(rows, key=lambda r: r["loop_wall_s"])[len(rows) // 2]


def run(args) -> dict:
    from step_sim.bridge.physics_record import without_wall_clock
    from step_sim.bridge.video import (
        LEGACY_STYLE,
        VIDEO_FPS,
        VIDEO_SIZE,
        VIDEO_STYLE,
        VideoStyle,
    )
    from step_sim.control.cell_paths import FAST, LEGACY
    from step_sim.episodes import EpisodeSpec
    from step_sim.sim.bench import host

    spec = EpisodeSpec(
        policy="reorient-space",
        task="pack_buffer3",
        seed=args.seed,
        max_items=3 if args.quick else None,
    )
    rounds = 1 if args.quick else ROUNDS
    rows: dict[str, list[dict]] = {"legacy": [], "fast": []}
    records: dict[str, dict] = {}
    episodes = {}
    for r in range(rounds):
        order = ("legacy", "fast") if r % 2 == 0 else ("fast", "legacy")
        for name in order:
            row, rec, episodes[name] = _episode_row(spec, LEGACY if name == "legacy" else FAST)
            rows[name].append(row)
            if name in records and without_wall_clock(records[name]) != without_wall_clock(rec):
                raise RuntimeError(f"the {name} paths played two different episodes")
            records[name] = rec
    legacy, fast = _median_row(rows["legacy"]), _median_row(rows["fast"])
    # rendering, on the final state of the fast episode: the legacy video (the overview at
    # the model's settings) first, then the fast style, whose settings replace the model's
    physics = episodes["fast"].cell_env.physics
    render = {
        "legacy": _render_cost(physics, LEGACY_STYLE, VIDEO_SIZE),
        "fast_overview": _render_cost(
            physics, VideoStyle(VIDEO_STYLE.quality, bin_panel=False), VIDEO_SIZE
        ),
        "fast": _render_cost(physics, VIDEO_STYLE, VIDEO_SIZE),
    }
    ratio = round(legacy["loop_wall_s"] / fast["loop_wall_s"], 3)
    out = {
        "bench": "physics",
        "policy": spec.policy,
        "task": spec.task,
        "seed": spec.seed,
        "rounds": rounds,
        "same_episode": without_wall_clock(records["legacy"])
        == without_wall_clock(records["fast"]),
        "legacy": legacy,
        "fast": fast,
        "speedup": ratio,
        "rounds_loop_wall_s": {k: [r["loop_wall_s"] for r in v] for k, v in rows.items()},
        "render": render,
        "video_fps": VIDEO_FPS,
        "host": host(),
    }
    if all(v is not None for v in render.values()):
        frames = fast["sim_s"] * VIDEO_FPS
        out["render_speedup"] = round(
            render["legacy"]["s_per_frame"] / render["fast"]["s_per_frame"], 3
        )
        out["episode_with_video_wall_s"] = {
            "legacy": round(legacy["loop_wall_s"] + frames * render["legacy"]["s_per_frame"], 1),
            "fast": round(fast["loop_wall_s"] + frames * render["fast"]["s_per_frame"], 1),
        }
    return out


def _render_cost(physics, style, size) -> dict | None:
    """Wall seconds per captioned frame of ``style`` (None: no GL backend)."""
    from step_sim.bridge.video import compose_frame, overlay
    from step_sim.errors import ConfigError
    from step_sim.sim.render import set_quality

    set_quality(physics, style.quality)
    try:
        compose_frame(physics, style, size)  # warm-up (context creation)
    except ConfigError:
        return None
    t0 = time.perf_counter()
    for _ in range(RENDER_FRAMES):
        overlay(compose_frame(physics, style, size), ["bench", "bench"])
    s = (time.perf_counter() - t0) / RENDER_FRAMES
    return {
        "s_per_frame": round(s, 4),
        "fps": round(1.0 / s, 2),
        "frame_size": style.frame_size(size),
    }

"""`step-sim bench sim`: physics real-time factor, render fps, suction detach accelerations.

Scene: pack_buffer3 with a full conveyor buffer and the 30-box layered stack in the bin,
the arm sweeping joints 1 and 5 sinusoidally (so the arm is never asleep). Real-time
factor = simulated seconds / wall seconds on this process's single thread, measured with
island sleep on (settled boxes asleep) and with sleep disabled (everything awake).
Render fps: overview camera at 640 x 480 through the active GL backend (EGL headless).
Suction: seal efficiency and ideal force per category, and the vertical lift acceleration
at which boxes of three sizes detach (top face, `suction_rig.detach_acceleration`).
"""

from __future__ import annotations

import os
import platform
import time

import mujoco
import numpy as np

from step_sim.sim.boxes import FACES, BoxSpec
from step_sim.sim.gripper import CUP_FORCE_N, N_CUPS, SealModel
from step_sim.sim.prefill import layered_stack


def _scene(seed: int):
    from step_sim import sim

    stack = layered_stack(seed=seed)
    rng = np.random.default_rng(seed)
    buffer = [
        BoxSpec(
            i,
            tuple(int(d) for d in rng.integers(1, 6, 3)),
            {f: int(rng.integers(0, 3)) for f in FACES},
        )
        for i in range(3)
    ]
    env = sim.load("pack_buffer3", seed=seed, specs=buffer + [s for s, _ in stack])
    env.reset()
    for n, (_, pos) in enumerate(stack):
        env.task.place_in_bin(env.physics, 3 + n, pos)
    return env


def _rtf(env, seconds: float) -> tuple[float, int]:
    task, physics = env.task, env.physics
    act_ids = np.asarray(physics.bind(task.arm.actuators).element_id)
    ctrl = physics.data.ptr.ctrl
    home = task.arm.home_qpos
    dt = physics.model.opt.timestep
    n = int(seconds / dt)
    t0 = physics.data.time
    wall = time.perf_counter()
    for k in range(n):
        t = t0 + k * dt
        ctrl[act_ids] = home + np.array([0.6 * np.sin(0.8 * t), 0, 0, 0, 0.3 * np.sin(1.1 * t), 0])
        task.step(physics, 1)
    wall = time.perf_counter() - wall
    awake = int(np.sum(physics.data.tree_asleep < 0))
    return seconds / wall, awake


def _render_fps(env, frames: int) -> float:
    from step_sim.sim.render import render_frame

    render_frame(env.physics, "overview", 640, 480)  # context creation excluded
    t = time.perf_counter()
    for _ in range(frames):
        render_frame(env.physics, "overview", 640, 480)
    return frames / (time.perf_counter() - t)


def _suction(quick: bool) -> dict:
    from step_sim.sim.suction_rig import detach_acceleration

    seal = SealModel()
    sizes = [(3, 3, 3)] if quick else [(2, 2, 2), (3, 3, 3), (3, 3, 4), (4, 4, 4), (5, 5, 5)]
    out = {}
    for cat, name in enumerate(("smooth", "taped", "labeled")):
        row = {
            "seal_efficiency": seal.efficiency(cat),
            "cup_force_n": round(CUP_FORCE_N * seal.efficiency(cat), 2),
            "six_cup_force_n": round(N_CUPS * CUP_FORCE_N * seal.efficiency(cat), 1),
            "detach_accel_mps2": {},
        }
        for dims in sizes:
            spec = BoxSpec(0, dims, dict.fromkeys(FACES, cat))
            key = "x".join(map(str, dims)) + f" ({spec.mass:.2f} kg)"
            row["detach_accel_mps2"][key] = round(detach_acceleration(spec, "top", tol=0.25), 2)
        out[name] = row
    out["note"] = (
        "detach_accel_mps2: smallest vertical lift acceleration (on top of g, 0.3 s burst) that "
        "drops the box, top face, 6 cups; 80.0 = still held at the 80 m/s^2 cap; 0.0 = drops "
        "under its own weight"
    )
    return out


def host() -> dict:
    """The machine a physics bench ran on (its load: shared machines skew the figures)."""
    return {
        "machine": platform.machine(),
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "cpus": os.cpu_count(),
        "load_avg_1min": round(os.getloadavg()[0], 2),
    }


def run(args) -> dict:
    quick = bool(getattr(args, "quick", False))
    seed = int(getattr(args, "seed", 0))
    sim_s = 2.0 if quick else 10.0
    env = _scene(seed)
    physics = env.physics
    env.task.step(physics, 1500)  # settle: belt stops, stack sleeps
    rtf_sleep, awake_sleep = _rtf(env, sim_s)
    physics.model.opt.enableflags &= ~int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    rtf_awake, awake_all = _rtf(env, sim_s)
    physics.model.opt.enableflags |= int(mujoco.mjtEnableBit.mjENBL_SLEEP)
    result = {
        "scene": {
            "task": "pack_buffer3",
            "boxes_in_bin": 30,
            "boxes_on_conveyor": 3,
            "nbody": int(physics.model.nbody),
            "ngeom": int(physics.model.ngeom),
            "timestep_s": float(physics.model.opt.timestep),
        },
        "physics": {
            "sim_seconds": sim_s,
            "rtf_sleep_on": round(rtf_sleep, 1),
            "awake_trees_sleep_on": awake_sleep,
            "rtf_sleep_off": round(rtf_awake, 1),
            "awake_trees_sleep_off": awake_all,
            "threads": 1,
        },
        "host": host(),
    }
    try:
        result["render"] = {
            "camera": "overview",
            "size": [640, 480],
            "fps": round(_render_fps(env, 5 if quick else 20), 2),
        }
    except Exception as exc:  # no GL backend: report, do not fail the physics numbers
        result["render"] = {"error": f"{type(exc).__name__}: {exc}"}
    result["suction"] = _suction(quick)
    return result

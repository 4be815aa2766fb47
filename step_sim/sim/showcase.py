"""A scripted pick-and-place for `step-sim render`: shows the cell working end to end.

Not the motion layer (step_sim.control does timed, limit-respecting trajectories); this
moves through a few IK waypoints with smoothstep joint interpolation: above slot 0,
down onto the box top, vacuum on, lift, over the bin, down to a free spot, release, home.
Loaded moves take the paper's transport time for the top face's category (3 s smooth,
6 s taped/plastic, 10 s labeled), so the seals hold for boxes of up to ~4 kg.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from step_sim.sim.reach import solve_down

TRANSPORT_S = {0: 3.0, 1: 6.0, 2: 10.0}
"""Loaded-move duration per surface category: the paper's real-cell transport times."""


SPOTS = ((0.46, 0.31), (0.46, 0.81))
"""Drop spots (bin frame x, y, m): 0.31 m from the walls, so a 40 cm box fits at any yaw."""


def pick_and_place(
    task, physics, on_step: Callable[[], None], spot=SPOTS[0], floor_z: float = 0.0
) -> bool:
    """Run the showcase on the box in slot 0, putting it down at bin-frame `spot` on a
    surface `floor_z` above the bin floor; `on_step` runs after every physics step.
    Returns True if the box ended inside the bin."""
    i = task.slots[0]
    if i is None:
        return False
    box = task.boxes[i]
    pos, _ = box.get_pose(physics)
    h = box.spec.size_m[2]
    top = pos + [0, 0, h / 2]
    place = task.bin.origin + np.r_[spot[0], spot[1], floor_z + h]
    acts = physics.bind(task.arm.actuators)
    vel = physics.bind(task.arm.velocity_actuators)
    q = task.arm.joint_positions(physics)

    def joint_path(path: list[np.ndarray], seconds: float) -> None:
        """Follow joint waypoints (piecewise linear) under one smoothstep time law."""
        nonlocal q
        path = [q.copy()] + [np.asarray(w, float) for w in path]
        seg = len(path) - 1
        # smoothstep peaks at 1.5x the mean speed: stretch the move to stay within 80 % of
        # the datasheet joint speeds
        travel = np.sum(np.abs(np.diff(np.array(path), axis=0)), axis=0)
        seconds = max(seconds, float(np.max(1.5 * travel / (0.8 * task.arm.velocity_limits))))
        n = int(seconds / physics.model.opt.timestep)
        for k in range(n):
            s = (k + 1) / n
            u = (3 * s**2 - 2 * s**3) * seg
            du = (6 * s - 6 * s**2) * seg / seconds
            j = min(int(u), seg - 1)
            acts.ctrl = path[j] + (path[j + 1] - path[j]) * (u - j)
            vel.ctrl = (path[j + 1] - path[j]) * du  # velocity feed-forward
            task.step(physics, 1)
            on_step()
        vel.ctrl = 0.0
        q = path[-1].copy()

    def joint_move(q1, seconds) -> None:
        joint_path([q1], seconds)

    def go(p_world, seconds, seed=None) -> None:
        """Straight tool line (IK every ~2 cm) so vertical moves stay vertical."""
        start = physics.bind(task.gripper.tool_site).xpos.copy()
        p_world = np.asarray(p_world, float)
        n = max(1, int(np.linalg.norm(p_world - start) / 0.02))
        path, q_prev = [], q if seed is None else seed
        for k in range(1, n + 1):
            q_k, _ = solve_down(start + (p_world - start) * k / n, task.layout, q_prev)
            path.append(q_k)
            q_prev = q_k
        joint_path(path, seconds)

    def travel(p_world, seconds) -> None:
        """Far moves: up to the home arm shape, swing axis 1, then down (clears the furniture)."""
        q1, ok = solve_down(np.asarray(p_world, float), task.layout)
        up = task.arm.home_qpos.copy()
        up[0], up[5] = q[0], q[5]
        joint_move(up, seconds * 0.25)
        swung = up.copy()
        swung[0], swung[5] = q1[0], q1[5]
        joint_move(swung, seconds * 0.5)
        joint_move(q1, seconds * 0.25)

    def wait(seconds) -> None:
        for _ in range(int(seconds / physics.model.opt.timestep)):
            task.step(physics, 1)
            on_step()

    travel(top + [0, 0, 0.15], 3.0)
    go(top + [0, 0, 0.002], 0.8, q)
    task.gripper.set_vacuum(physics, True)
    wait(0.2)
    loaded = TRANSPORT_S[box.spec.category("top")]
    go(top + [0, 0, 0.45], 0.15 * loaded, q)
    rim = task.bin.origin[2] + task.bin.inner[2]
    above = place.copy()
    above[2] = max(place[2] + 0.3, rim + h + 0.10)  # box bottom 10 cm over the walls
    travel(above, 0.6 * loaded)
    go(place + [0, 0, 0.01], 0.25 * loaded, q)
    task.gripper.set_vacuum(physics, False)
    wait(0.3)
    go(above, 1.0, q)
    lo = task.bin.origin
    p = np.array(box.get_pose(physics)[0])
    inside = bool(np.all(p > lo) and np.all(p < lo + task.bin.inner))
    if not inside:  # dropped or never lifted: clear it so the queue can advance
        task.park_box(physics, i)
    task.advance(physics, 0)
    wait(0.5)
    return inside

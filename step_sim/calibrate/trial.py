"""One calibration trial: a single pick-and-place action, executed and timed in physics.

Each trial runs on the ``pack_buffer1`` cell (one box on the conveyor) built for its box
(dims, every face in the trial's surface category), from a fresh reset, with the default
:class:`~step_sim.control.executor.Executor` (speed from the load, retries down the
ladder) less its retreat once the action ends (untimed: the trial's times end at the
release). The box is picked by the trial's face, starting at the trial's level, and placed
at the trial's grid position on the bin floor. The result is the planned trial plus what
the executor measured (the action's typed outcome, its times and retries, the level the
successful carry ran at) and the trial's wall seconds (machine dependent, for budgets).
A trial with a ``seal_scale`` key (``calibrate(..., seal_scale=X)``, the seal sensitivity
study) runs on a cell whose gripper has ``SealModel.scaled(X)``; without it, the shipped
seal model.

Compiled cells are cached per worker process, one per box size for the three surface
categories (model building costs ~0.3 s, a trial a few seconds); the calibration sorts
its plan by box so that a worker meets the same box in a row, and the cache keeps only
the last :data:`CACHE_CELLS` cells (one cell is ~13 MB resident; the default plan
meets 54 box sizes, 162 size x category pairs).
"""

from __future__ import annotations

import time
from collections import OrderedDict

import numpy as np

from step_sim.bins import PAPER_BIN
from step_sim.calibrate.plan import trial_bin
from step_sim.control.cell_paths import FAST, CellPaths

CACHE_CELLS = 6
"""Compiled cells kept per worker (least recently used ones are dropped)."""

_ENVS: OrderedDict = OrderedDict()


def env_for(dims, category: int, seal_scale: float = 1.0, bin_name: str = PAPER_BIN):
    """The cell for a box of ``dims`` with every face in ``category`` and the gripper's
    seal ``SealModel.scaled(seal_scale)``, laid out for the packing bin ``bin_name``
    (cached per size, seal scale and bin, LRU; a cached cell of another category is
    resurfaced: the category is no part of the physics, and a compile costs ~0.3 s)."""
    from step_sim import sim
    from step_sim.sim.gripper import SealModel
    from step_sim.sim.layout import layout_for

    seal = SealModel.scaled(seal_scale)
    key = (*(int(d) for d in dims), float(seal_scale), bin_name)
    surfaces = dict.fromkeys(sim.FACES, int(category))
    if key in _ENVS:
        _ENVS.move_to_end(key)
        env = _ENVS[key]
        if env.task.boxes[0].spec.surfaces != surfaces:
            env.task.resurface(env.physics, 0, surfaces)
        return env
    spec = sim.BoxSpec(0, key[:3], surfaces)
    _ENVS[key] = sim.load("pack_buffer1", 0, specs=[spec], seal=seal, layout=layout_for(bin_name))
    while len(_ENVS) > CACHE_CELLS:
        _ENVS.popitem(last=False)
    return _ENVS[key]


def clear_cells() -> None:
    """Drop this process's cached cells (the next trial compiles its cell afresh)."""
    _ENVS.clear()


def execute_trial(
    env, trial: dict, slot: int | None = None, paths: CellPaths = FAST, config=None, creep=False
):
    """Reset ``env`` and pick a box by the trial's face, from the trial's start level, onto
    the trial's floor cell: box 0, or (``slot``) the box the reset put in that conveyor
    slot. Returns (measurement, executor). Shared by the main trials and the slot runs
    (``slots.run_slot_trial``). ``paths``: the cell's hot-path implementations (the
    legacy ones measure the same trial, slower). ``config``: the executor's
    ``ExecutorConfig`` (default: the episode's, less its untimed retreat). ``creep``: plan
    as for an item the grid was offered only at a creep (``Executor.execute``)."""
    from step_sim.bridge import empty_heightmap, place_target
    from step_sim.control.executor import Executor
    from step_sim.control.executor_config import ExecutorConfig
    from step_sim.control.grasp import place_rotation
    from step_sim.control.physics_cell import task_cell

    env.reset()
    task = env.task
    cell = task_cell(env, paths=paths)
    box = 0 if slot is None else task.slots[slot]
    size = (np.abs(place_rotation(trial["face"])) @ np.array(trial["dims"], float)).astype(int)
    placement = {
        "face": trial["face"],
        "rotated": False,
        "position": trial["position"],
        "size": size.tolist(),
    }
    target = place_target(task, placement, trial["dims"], empty_heightmap(task.layout))
    # the trial ends at the settled release: no untimed retreat (ExecutorConfig.retreat)
    ex = Executor(cell, ExecutorConfig(retreat=False) if config is None else config)
    return ex.execute(box, box, trial["face"], target, trial["level"], creep), ex


def trial_seal_scale(trial: dict) -> float:
    """The seal scale a planned trial runs at (its ``seal_scale`` key; 1.0 without)."""
    return float(trial.get("seal_scale", 1.0))


def run_trial(trial: dict) -> dict:
    """Execute one trial in a fresh episode of its cell; returns the trial plus results."""
    t0 = time.time()
    env = env_for(trial["dims"], trial["category"], trial_seal_scale(trial), trial_bin(trial))
    m, ex = execute_trial(env, trial)
    return {
        **trial,
        "total_s": m.total_s,
        "transport_s": m.transport_s,
        "reorient_s": m.reorient_s,
        "retry_s": m.retry_s,
        "retries": m.retries,
        "placed": bool(m.released),
        "outcome": m.outcome.value,
        "status": m.status,
        # the level the successful carry ran at (the load rule's choice, >= the start)
        "level_used": int(m.level) if m.released else None,
        "safety_factor": round(float(m.safety_factor), 3) if m.released else None,
        "a_tool": round(float(m.a_tool), 4) if m.released else None,
        "failures": list(ex.failures),
        "wall_s": time.time() - t0,
    }

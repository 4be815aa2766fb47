"""Task registry: `step_sim.sim.load(name, seed, **kw)` -> a composer Environment."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from dm_control import composer

from step_sim.errors import ConfigError, unknown_name
from step_sim.sim.boxes import FACES, BoxSpec
from step_sim.sim.gripper import SealModel
from step_sim.sim.layout import DEFAULT_LAYOUT, CellLayout
from step_sim.sim.task import PackingTask


@dataclass(frozen=True)
class TaskConfig:
    """A registered cell configuration."""

    buffer_size: int
    """Conveyor pick slots k (the packing buffer)."""
    n_boxes: int = 40
    """Boxes a cell shown without an episode holds (``step-sim render``)."""
    item_low: int = 1
    """Smallest box edge in cells of such a cell's boxes."""
    item_high: int = 5
    """Largest box edge in cells (5 x 8 cm = 40 cm, the paper's 10-45 cm range)."""


TASKS: dict[str, TaskConfig] = {
    "pack_buffer3": TaskConfig(buffer_size=3),
    "pack_buffer5": TaskConfig(buffer_size=5),
    "pack_buffer1": TaskConfig(buffer_size=1, n_boxes=4),
}


def load(
    name: str,
    seed: int = 0,
    items: Sequence | None = None,
    seal: SealModel | None = None,
    layout: CellLayout = DEFAULT_LAYOUT,
    specs: Sequence[BoxSpec] | None = None,
) -> composer.Environment:
    """Build a registered cell for the boxes it is given, in stream order: `specs`
    (BoxSpecs) or `items` (duck-typed: ``id``, ``dims``, ``surfaces``). The cell draws no
    boxes itself; the join does (``step_sim.bridge.setup``)."""
    if name not in TASKS:
        raise unknown_name("task", name, TASKS)
    cfg = TASKS[name]
    if specs is None:
        if items is None:
            raise ConfigError(f"task {name}: pass the cell's boxes (specs= or items=), got none")
        specs = [BoxSpec.from_item(it, layout.cell_m) for it in items]
    for s in specs:
        missing = [f for f in FACES if f not in s.surfaces]
        if missing:
            raise ConfigError(f"item {s.item_id} has no surface category for faces {missing}")
    task = PackingTask(list(specs), cfg.buffer_size, layout, seal, name=name)
    env = composer.Environment(
        task,
        random_state=int(seed),
        strip_singleton_obs_buffer_dim=True,
        recompile_mjcf_every_episode=False,
    )
    # dm_control compiles the model in the constructor and, with
    # recompile_mjcf_every_episode=False, once more at the first reset (its "never
    # compiled" flag is set after the constructor's compile). No entity of the cell edits
    # its MJCF per episode (none defines initialize_episode_mjcf), so that second compile
    # builds the same model: ~0.13 s of every cell built, a sixth of a calibration
    # trial's set-up. ``tests/sim/test_registry.py`` holds the reset to the same physics.
    env._mjcf_never_compiled = False
    return env


def registered() -> tuple[str, ...]:
    return tuple(TASKS)

"""One physics episode in closed loop: the grid decides, the arm executes, the grid then
holds what physics did before the next decision.

* a box that settled on its planned pose (``Outcome.PLACED``: within the executor's
  ``fallen_mm`` / ``tipped_deg``) stays as planned;
* a box that came to rest elsewhere inside the bin is withdrawn from the grid
  (``PackingEnv.withdraw_last``) and its world bounding box, voxelized outward, becomes an
  obstacle (:func:`~step_sim.bridge.pose.obstacle_cells`; a tilted box blocks its columns
  up to the bin top: nothing is stacked on a slanted face);
* a box that ended outside the bin (never picked, dropped off the bin, left on the belt)
  is withdrawn without an obstacle, its outcome becomes ``Outcome.OUTSIDE`` (the join sees
  the bin, the executor does not), and it leaves the cell;
* a box placed earlier that physics moved since (knocked by a later action, or settled
  tilted) stays placed in the grid and also becomes an obstacle where it really lies
  (:func:`~step_sim.bridge.cell_checks.moved_blocks`, ``PackingEnv.obstruct``); one
  pushed out of the bin is listed in ``sim.moved_outside``.

No box leaves the accounting: every action is a placement or a ``"removed"`` entry of the
record and has its ``"sim"`` action entry. The record is the env's (schema
step-sim.episode/1, with ``"removed"``) whose ``time_cost`` are the measured ``total_s``
(cost model "measured"), plus the ``"sim"`` extras (docs/design.md). This module neither
prints nor writes files: :func:`run_closed_loop` returns a :class:`PhysicsEpisode`.

The loop is a :class:`ClosedLoop` (the episode's state: the cell, the executor and what
the record accumulates) stepped by named phases: :meth:`~ClosedLoop.decide` (the grid
chooses and places an item-face), :meth:`~ClosedLoop.execute` (the arm runs it),
:meth:`~ClosedLoop.check` (a refusal on the belt: the grid decides again, kept off the
spot or without the face, :mod:`step_sim.bridge.refusals`),
:meth:`~ClosedLoop.account` (the grid takes what physics did, the action's entry) and
:meth:`~ClosedLoop.settle` (the belt moves up, moved boxes become obstacles);
:meth:`~ClosedLoop.record` assembles the record at the end
(:mod:`step_sim.bridge.physics_record`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from step_sim.bridge.cell_checks import moved_blocks
from step_sim.bridge.physics_record import PhysicsEpisode, physics_record
from step_sim.bridge.pose import in_bin, obstacle_cells, place_target
from step_sim.bridge.refusals import Refusals
from step_sim.bridge.setup import (
    CELL_ITEMS,
    box_specs,
    drop_start_levels,
    episode_items,
    start_levels,
)
from step_sim.bridge.video import VIDEO_STYLE, VideoStyle
from step_sim.control.cell_paths import FAST, CellPaths
from step_sim.episodes import Episode
from step_sim.errors import ConfigError, SimulationError
from step_sim.packing.faces import N_FACES
from step_sim.packing.support import support_case


@dataclass
class Decision:
    """One grid decision, placed in the grid and turned into the arm's target."""

    before: object
    """The grid's bin before the placement (``BinState``)."""
    snapshot: object
    """The env before the placement (restored when the cell refuses it)."""
    planned_s: float
    """The grid's time cost of the action."""
    placement: object
    """The grid's placement (``packing.env.Placement``)."""
    support: str
    """The grid's support case of the placement, on the heightmap it was made on."""
    box: int
    """The cell's box index of the item."""
    slot: int
    """The belt slot the box stands in."""
    start_pose: tuple
    """The box's pose before the action."""
    target: object
    """Where the arm sets the box down (``control.paths.PlaceTarget``)."""
    surface: int
    """The surface category of the grasped face."""
    level: int
    """The speed level the action starts at."""
    truncated: bool
    """The grid's step truncated the episode."""
    creep: bool = False
    """The grid was offered the item only at a creep (no face it is carried by at ladder
    speed: ``grip_check.CellGripFilter.allowed``); the executor plans for one."""


def run_closed_loop(
    episode: Episode,
    on_action: Callable[[dict], None] | None = None,
    paths: CellPaths = FAST,
    video_style: VideoStyle = VIDEO_STYLE,
) -> PhysicsEpisode:
    """Play ``episode`` (a physics :class:`~step_sim.episodes.EpisodeSpec`, built) in the
    MuJoCo cell. ``on_action`` sees each action's record entry as it ends (progress).
    ``paths`` and ``video_style`` choose implementations, not outcomes: the legacy ones
    (``control.cell_paths.LEGACY``, ``bridge.video.LEGACY_STYLE``) play the same episode
    slower (``step-sim bench physics`` runs both)."""
    return ClosedLoop(episode, on_action, paths, video_style).run()


class ClosedLoop(Refusals):
    """The state of one closed-loop episode and the phases that step it."""

    def __init__(self, episode: Episode, on_action, paths: CellPaths, video_style: VideoStyle):
        spec = episode.spec
        if spec.task is None:
            raise SimulationError(f"episode spec of {spec.policy} has no physics task")
        self.t0 = time.perf_counter()
        self.episode, self.spec, self.env, self.on_action = episode, spec, episode.env, on_action
        self.obs = episode.reset()
        self.n_actions = (
            CELL_ITEMS[spec.grid_bin.name] if spec.max_items is None else int(spec.max_items)
        )
        self.items = episode_items(self.env, self.n_actions)
        self.by_id = {it.id: it for it in self.items}
        self._build_cell(paths, video_style)
        self.levels = start_levels(spec.cost_model.text(), spec.start_rule)
        self.floor = {} if spec.drop_floor is None else drop_start_levels(spec.drop_floor)
        """(surface category, mass class) -> the certified start level no action goes below."""
        self.t_loop = time.perf_counter()
        self.entries: list[dict] = []
        """The record entry of each executed action."""
        self.rejected: list[dict] = []
        """Item-faces the cell refused with the box still on the belt."""
        self.diverted: list[int] = []
        """Items sent down the reject lane (no face the cell can do, or tipped)."""
        self.pending_s = 0.0
        """Arm seconds of refusals not yet charged to an action."""
        self.rest_s = 0.0
        """Seconds the arm waited for the belt's boxes to come to rest past the fixed
        belt wait (``belt.wait_for_belt``)."""
        self.measured: dict[int, float] = {}
        """Item -> the measured seconds its action took."""
        self.faces: dict[str, int] = {}
        """Executed actions per face."""
        self.moved: dict[int, tuple | None] = {}
        """Item -> the obstacle block its real pose claims (None: outside the bin)."""
        self.stopped: str | None = None
        """Why the loop stopped before the grid's episode ended."""
        self.done = not bool(self.obs["action_mask"].any())

    def _build_cell(self, paths: CellPaths, video_style: VideoStyle) -> None:
        """The physics cell of the episode's boxes (its gripper with the spec's seal,
        ``SealModel.scaled(spec.seal_scale)``, the one the grid's mask reads), its executor
        and the video."""
        from step_sim import sim
        from step_sim.bridge.video import EpisodeVideo
        from step_sim.control.executor import Executor
        from step_sim.control.physics_cell import task_cell
        from step_sim.sim.gripper import SealModel
        from step_sim.sim.layout import layout_for

        env, spec = self.env, self.spec
        seal = SealModel.scaled(spec.seal_scale)
        self.cell_env = sim.load(
            spec.task,
            self.episode.physics_seed,
            specs=box_specs(self.items),
            seal=seal,
            layout=layout_for(spec.grid_bin.name),
        )
        self.cell_env.reset()
        self.task, self.physics = self.cell_env.task, self.cell_env.physics
        if tuple(env.config.bin_size) != tuple(self.task.bin.grid):
            raise ConfigError(
                f"packing bin {tuple(env.config.bin_size)} is not the cell's grid "
                f"{tuple(self.task.bin.grid)} (CellLayout.grid)"
            )
        self.cell = task_cell(self.cell_env, paths=paths)
        self.video = None
        if spec.video is not None:
            self.video = EpisodeVideo(spec.video, self.cell, self.physics, style=video_style)
        self.executor = Executor(self.cell)
        self.index = {int(b.spec.item_id): i for i, b in enumerate(self.task.boxes)}

    # ------------------------------------------------------------------- the loop
    def run(self) -> PhysicsEpisode:
        try:
            while not self.done:
                if len(self.entries) + len(self.diverted) >= self.n_actions:
                    self.stopped = (
                        f"the cell holds {len(self.items)} boxes ({self.n_actions} actions)"
                    )
                    break
                d = self.decide()
                m = self.execute(d)
                if not self.check(d, m):
                    self.account(d, m)
                    self.settle(d)
                self.lane_stuck()
        finally:
            if self.video is not None:
                self.video.close()
        return self.record()

    def decide(self) -> Decision:
        """The policy chooses an item-face, the grid places it; its target in the cell."""
        env, task = self.env, self.task
        before, snap = env.bin.copy(), env.snapshot()
        action = self.episode.policy.act(env, self.obs, self.episode.preference)
        planned_s = env.time_cost(action)
        self.obs, _, term, trunc, info = env.step(action)
        self.done = term or trunc
        pl = info["placement"]
        item, box = self.by_id[int(pl.item)], self.index[int(pl.item)]
        if box not in task.slots:
            raise SimulationError(f"item {pl.item} is not on the conveyor (slots {task.slots})")
        slot = task.slots.index(box)
        if slot != action // N_FACES:  # the table's slot term prices buffer positions
            raise SimulationError(
                f"item {pl.item} stands in belt slot {slot} but buffer position "
                f"{action // N_FACES}: the grid's buffer and the belt disagree"
            )
        surface = int(item.surfaces[pl.face])
        return Decision(
            before=before, snapshot=snap, planned_s=planned_s, placement=pl,
            support=support_case(before.heightmap, pl.size, pl.position).value,
            box=box, slot=slot, start_pose=self.cell.box_pose(box),
            target=place_target(task, pl.to_json(), item.dims, before.heightmap), surface=surface,
            level=self._start_level(pl.face, surface, box), truncated=trunc,
            creep=self._creep(item),
        )  # fmt: skip

    def _creep(self, item) -> bool:
        """Whether the env's grip filter offers ``item`` only at a creep
        (``FaceFilter.last_resort``)."""
        ff = self.env.config.face_filter
        return ff is not None and ff.last_resort(item, frozenset(self.env.config.faces))

    def _start_level(self, face: str, surface: int, box: int) -> int:
        """The action's first level: the start rule's for the face and surface, no faster
        than the certified drop floor of the box's surface and mass class."""
        from step_sim.cartons import mass_class

        cls = mass_class(float(self.task.boxes[box].spec.mass))
        return max(self.levels.get((face, surface), 0), self.floor.get((surface, cls), 0))

    def execute(self, d: Decision):
        """The arm runs the decision; its ``MeasuredAction``."""
        pl = d.placement
        if self.video is not None:
            self.video.start_action(int(pl.item), pl.face, d.level)
        return self.executor.execute(
            d.box, int(pl.item), pl.face, d.target, start_level=d.level, creep=d.creep
        )

    def account(self, d: Decision, m) -> None:
        """Charge the action its time (with the refusals before it), let the grid take
        what physics did, and write the action's record entry."""
        pl = d.placement
        m.total_s += self.pending_s  # time the arm spent on rejected plans before this one
        self.pending_s = 0.0
        self.faces[pl.face] = self.faces.get(pl.face, 0) + 1
        self.measured[int(pl.item)] = float(m.total_s)
        if not m.outcome.on_target:
            self._withdraw(d, m)
        p_end = self.cell.box_pose(d.box)[0]
        entry = m.to_record() | {
            "settle_xy_mm": round(float(np.linalg.norm(p_end[:2] - d.target.pos[:2]) * 1000), 2),
            "face": pl.face,
            "surface": d.surface,
            "mass_kg": round(float(self.task.boxes[d.box].spec.mass), 4),
            "start_level": int(d.level),
            "planned_s": round(float(d.planned_s), 4),
            "support": d.support,
            "cell": [int(v) for v in pl.position],
            "slot": int(d.slot),
        }
        self.entries.append(entry)
        if self.video is not None:
            self.video.end_action(int(pl.item), pl.face, m.level, m.total_s, m.outcome)
        if self.on_action is not None:
            self.on_action(entry)

    def _withdraw(self, d: Decision, m) -> None:
        """A box that did not settle on target leaves the grid: an obstacle where it lies
        in the bin, or (outside the bin) out of the cell as ``Outcome.OUTSIDE``."""
        from step_sim.control.outcome import Outcome

        cell, task, box = self.cell, self.task, d.box
        p_box, R_box = cell.box_pose(box)
        block = None
        if in_bin(task.bin, p_box):
            tilted = m.tilt_deg > self.executor.cfg.tipped_deg
            he = cell.box_half_extents(box)
            block = obstacle_cells(task.bin, self.env.bin.size, p_box, R_box, he, tilted)
            m.note(
                f"(in the bin: obstacle {block[0]}..{block[1]})"
                if block
                else "(in the bin, outside the grid)"
            )
        else:  # out of the bin (belt, floor, rim): the box leaves the cell
            task.park_box(self.physics, box)
            m.outcome = Outcome.OUTSIDE
            m.note("(outside the bin: removed from the cell)")
        self.obs, term = self.env.withdraw_last(
            d.before, block, time_cost=round(float(m.total_s), 4), reason=m.status
        )
        self.done = term or d.truncated

    def settle(self, d: Decision) -> None:
        """The belt brings the next box up (no action's time, as in the paper; this also
        refreshes teleported boxes' poses), and placed boxes physics moved (knocked,
        settled tilted) become obstacles where they really lie, else the next plans aim
        at the space they took."""
        self.task.advance(self.physics, d.slot)
        self.wait_for_belt()
        for item, block in moved_blocks(
            self.env.placements, self.task, self.cell, self.by_id, self.index, self.env.bin.size
        ):
            if self.moved.get(item, ()) == block:
                continue
            self.moved[item] = block
            if block is not None:
                self.obs, self.done = self.env.obstruct(block, item, "moved after its placement")

    # ----------------------------------------------------------------- the record
    def record(self) -> PhysicsEpisode:
        """The episode record: the env's, priced by the measured seconds, with ``sim``
        (:func:`~step_sim.bridge.physics_record.physics_record`)."""
        return physics_record(self)

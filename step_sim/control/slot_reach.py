"""Which side faces of a box the cell can grasp from each belt slot, asked before the grid
decides (the env's ``slot_filter``, ``packing.face_filter.SlotFilter``).

The executor reaches a side face directly where the box stands or, where it cannot (IK,
the arm meets the belt), through the staging table: it picks the box by its top, sets it
down turned and picks the face there. Both parts that do not depend on the target can be
asked up front, by the executor's own planner on a cell of its own holding one box of the
item's size and surfaces in that slot (no belt neighbours, the arm at home):

* **direct**: some grasp candidate whose grip holds the box to one of the face's place
  orientations has an approach and a grasp that plan (:meth:`PickPlanner.can_grasp`);
* **staged**: for some turn on the table the face is graspable there, and the pick by the
  top onto the table plans (:meth:`Staging.can_stage`).

A face that is neither is masked in that slot: without the mask the grid chooses it, the
cell refuses it before the box moves and the grid decides again (in whole-bin round 3, 8
of ReorientSpace-3's 21 side-face refusals were 1-cell-wide boxes whose top face no cup
placement holds, standing in the downstream slot, where the side face is out of reach).
What the check cannot see (a neighbour on the belt, the carry to the target) is still
refused by the executor. The top face is not asked: the reach map certifies tool-down
picks from every slot (``step-sim reach-map``: 0 unreachable belt slots).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

SIDE_FACES = ("front", "back", "left", "right")
"""The faces the check asks about (the top is certified by the reach map)."""
CACHE_CELLS = 16
"""Reach cells (one per box size and cell) this process keeps compiled."""

_ANSWERS: dict = {}
"""(bin, task, seal scale, size, face surface, top surface, face, slot) -> reachable, for
every filter of this process: an answer is a function of its key alone (the reach cell is
reset to it, the planner's IK is memoized on exact inputs), so episodes played one after
the other in a worker share them."""
_CELLS: OrderedDict = OrderedDict()


@dataclass
class CellSlotReach:
    """The env's ``slot_filter`` of the suction cell (see module docstring)."""

    bin: str = "whole"
    """The packing bin whose cell layout the check builds (``step_sim.bins``)."""
    task: str = "pack_buffer3"
    """The registered cell whose belt slots the grid's buffer positions are."""
    seal_scale: float = 1.0
    """The cell's seal model (``SealModel.scaled``), as the episode's cell has it."""
    name: str = "cell-reach"
    """Recorded in the episode record's ``env.slot_filter``."""

    def allowed_at(self, item, slot: int, faces) -> frozenset[str]:
        """Of ``faces``, those the cell can grasp ``item`` by from belt slot ``slot``."""
        ok = set()
        for face in faces:
            if face not in SIDE_FACES:
                ok.add(face)
                continue
            key = (self.bin, self.task, float(self.seal_scale), tuple(int(d) for d in item.dims),
                   int(item.surfaces[face]), int(item.surfaces["top"]), face, int(slot))  # fmt: skip
            if key not in _ANSWERS:
                _ANSWERS[key] = self._reachable(item, face, int(slot))
            if _ANSWERS[key]:
                ok.add(face)
        return frozenset(ok)

    def _reachable(self, item, face: str, slot: int) -> bool:
        import mujoco

        env, cell, executor = self._cell(item)
        env.task.feed_slot(env.physics, slot, 0, settled=True)
        mujoco.mj_forward(env.physics.model.ptr, env.physics.data.ptr)
        executor.planner.start(0)
        if executor.planner.can_grasp(0, face, cell.arm_q()):
            return True
        bin_ = env.task.bin
        rim = float(bin_.origin[2] + bin_.inner[2])
        return executor.staging.can_stage(0, face, rim)

    def _cell(self, item):
        """(env, cell, executor) holding one box of the item's size, resurfaced as the item."""
        import step_sim.sim as sim
        from step_sim.control.executor import Executor
        from step_sim.control.physics_cell import task_cell
        from step_sim.sim.gripper import SealModel
        from step_sim.sim.layout import layout_for

        dims = tuple(int(d) for d in item.dims)
        key = (self.bin, self.task, float(self.seal_scale), dims)
        surfaces = {f: int(item.surfaces[f]) for f in sim.FACES}
        if key in _CELLS:
            _CELLS.move_to_end(key)
            env, cell, executor = _CELLS[key]
            if env.task.boxes[0].spec.surfaces != surfaces:
                env.task.resurface(env.physics, 0, surfaces)
            return env, cell, executor
        env = sim.load(self.task, 0, specs=[sim.BoxSpec(0, dims, surfaces)],
                       seal=SealModel.scaled(self.seal_scale), layout=layout_for(self.bin))  # fmt: skip
        env.reset()
        cell = task_cell(env)
        _CELLS[key] = (env, cell, Executor(cell))
        while len(_CELLS) > CACHE_CELLS:
            _CELLS.popitem(last=False)
        return _CELLS[key]

"""What the closed loop does with an item-face the cell could not do before the box moved,
and with the boxes the grid sends down the reject lane.

:class:`Refusals` is a part of :class:`~step_sim.bridge.closed_loop.ClosedLoop` (a mixin on
its state: the env, the cell, its task and physics, the executor, ``obs`` / ``done``,
``rejected``, ``diverted``, ``pending_s``, the item and box indexes). A refusal restores the
grid to before the decision and tells it what failed:

* the executor grasped the box in planning but found no carry to the target
  (``Executor.target_failed``: an arm link, the plate or a cup meets a neighbour or a wall
  on the way down): the item is kept off that spot (its footprint there) by every face and
  proposed elsewhere (``PackingEnv.exclude_spot``), up to :data:`SPOTS_PER_ITEM` spots;
* else (no grasp of the face from where the box stands, or the item's spots are used up):
  the item-face is masked (``PackingEnv.forbid``);

and a box that tipped on the belt, or has no face left, goes down the reject lane.
"""

from __future__ import annotations

from step_sim.bridge.belt import wait_for_belt
from step_sim.bridge.cell_checks import OnBelt, blockers, left_on_belt
from step_sim.packing.placement_tool import footprint

SPOTS_PER_ITEM = 2
"""Target spots an item is kept out of after carries to them failed in planning; a further
such failure masks the face. In whole-bin round 4, 6 of STEP-3's 29 refusals before the box
moved asked an item for a spot again, by another face, after a carry of it there had
failed (contact ReorientSpace-3: 3 of 24); each was refused again."""


class Refusals:
    """The closed loop's refusals and reject lane (see module docstring)."""

    def check(self, d, m) -> bool:
        """True where the cell could not do the item-face of decision ``d`` before the box
        moved (``m``: its ``MeasuredAction``): the grid decides again without it (the box
        stays on the belt, nothing is lost); a box that tipped on the belt, or has no face
        left, goes down the reject lane."""
        env, pl, task = self.env, d.placement, self.task
        belt = left_on_belt(m, d.start_pose, self.cell.box_pose(d.box), task, d.slot)
        if belt is OnBelt.NO:
            return False
        env.restore(d.snapshot)
        moved_target = belt is OnBelt.UPRIGHT and self._move_target(pl)
        if belt is OnBelt.UPRIGHT and not moved_target:
            self.obs, self.done = env.forbid(int(pl.item), pl.face)
        self.pending_s += float(m.total_s)
        refusal = {"item": int(pl.item), "face": pl.face, "outcome": m.outcome.value,
                   "reason": m.reason, "sim_s": round(float(m.total_s), 4),
                   "cell": [int(v) for v in pl.position], "size": [int(v) for v in pl.size],
                   "rotated": bool(pl.rotated), "slot": int(d.slot),
                   "spot_excluded": bool(moved_target)}  # fmt: skip
        if self.executor.blocked:
            refusal["blockers"] = blockers(
                self.cell, d.box, env.placements, task, self.by_id, self.index
            )
        self.rejected.append(refusal)
        if belt is OnBelt.TIPPED or all(
            (int(pl.item), f) in env.forbidden for f in env.config.faces
        ):
            self._off_the_belt(d.box, d.slot)
            why = "tipped on the belt" if belt is OnBelt.TIPPED else "no face the cell can do"
            self.obs, self.done = env.divert(int(pl.item), f"diverted: {why}")
            self.diverted.append(int(pl.item))
        return True

    def _move_target(self, pl) -> bool:
        """Keep the item of placement ``pl`` off its spot where the executor found no carry
        there (``Executor.target_failed``) and the item has fewer than
        :data:`SPOTS_PER_ITEM` excluded spots; True where it did."""
        item = int(pl.item)
        if not self.executor.target_failed:
            return False
        spots = self.env.excluded.get(item, set())
        if len(spots) >= SPOTS_PER_ITEM or footprint(pl.position, pl.size) in spots:
            # a spot refused twice masks the face: the grid must not ask for it again
            return False
        self.obs, self.done = self.env.exclude_spot(item, pl.position, pl.size)
        return True

    def lane_stuck(self) -> None:
        """The boxes of items the grid sent down the reject lane from the buffer (offered
        only as a last resort and fitting nowhere: ``PackingEnv.stuck``) leave the belt,
        which moves up, in the order the grid sent them."""
        for item in self.env.stuck:
            if item in self.diverted or item not in self.index:
                continue  # done, or drawn past the boxes the cell holds (the loop stops)
            box = self.index[item]
            self._off_the_belt(box, self.task.slots.index(box))
            self.diverted.append(item)

    def _off_the_belt(self, box: int, slot: int) -> None:
        """Box ``box`` leaves belt slot ``slot`` down the reject lane; the belt moves up."""
        self.task.park_box(self.physics, box)
        self.task.advance(self.physics, slot)
        self.wait_for_belt()

    def wait_for_belt(self) -> None:
        """The arm waits for the belt after it moved up (``belt.wait_for_belt``)."""
        self.rest_s += wait_for_belt(self.executor.mover, self.cell, self.task.slots)

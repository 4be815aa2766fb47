"""The cost table's optional conveyor-slot axis (``step-sim.costs/1``, read by ``TableCost``).

``step-sim calibrate --slot-boxes N`` (``step_sim.calibrate.slots``) measures, per face,
how much longer (or shorter) an action takes when the item is picked from each slot of
the episodes' 3-slot belt, with neighbours beside it, than the main trials' one box alone
on the belt::

    "slot": {"task": "pack_buffer3",
             "add": {"top": [0.4, -0.2, 1.1], "front": [-2.6, 0.3, -1.9], ...},
             "ci95": {...}, "n": {...}, "source": {...}}

The grid's buffer position is the belt slot: the cell feeds its slots in stream order and
moves the boxes upstream of a pick one slot on, as the grid's buffer drops the picked
item and appends the next (``step_sim.sim.task.PackingTask.advance``). An item in buffer
position ``s`` gets ``add[face][s]`` on top of its face x surface mean; a position past the
listed slots (a buffer longer than the belt) gets none, and neither does a cost asked
without a position. A total below zero is clipped to zero.
"""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.checks import MAX_SECONDS, number
from step_sim.errors import RecordError
from step_sim.packing.faces import FACES


@dataclass(frozen=True)
class SlotTerm:
    """Per face, the seconds added to an action picked from each buffer slot."""

    add: dict[str, tuple[float, ...]]
    """Face -> per-slot addend (seconds, signed), slot 0 first."""
    task: str
    """The cell whose slots were measured."""

    def offset(self, face: str, slot: int | None) -> float:
        """The addend for ``face`` from buffer position ``slot`` (0 off the listed slots)."""
        row = self.add[face]
        return row[slot] if slot is not None and 0 <= slot < len(row) else 0.0


def slot_term(data: dict) -> SlotTerm | None:
    """The table's ``slot`` block as a :class:`SlotTerm`; None if the table has none."""
    block = data.get("slot")
    if block is None:
        return None
    add = block.get("add") if isinstance(block, dict) else None
    if not isinstance(add, dict) or set(add) != set(FACES):
        raise RecordError(f"cost table 'slot' needs 'add' with exactly the faces {FACES}")
    rows, width = {}, None
    for face in FACES:
        row = add[face]
        if not isinstance(row, list) or not row:
            raise RecordError(f"cost table slot.add.{face} {row!r} must be a non-empty list")
        rows[face] = tuple(
            number(
                v, f"cost table slot.add.{face}[{i}]", -MAX_SECONDS, MAX_SECONDS, error=RecordError
            )
            for i, v in enumerate(row)
        )
        if width is not None and len(row) != width:
            raise RecordError(
                f"cost table slot.add rows must have one length, {face} has {len(row)}"
            )
        width = len(row)
    return SlotTerm(rows, str(block.get("task", "")))

"""The face filter: which faces of an arriving item the executing cell can carry.

The packing core only asks (:class:`FaceFilter`, ``EnvConfig.face_filter``); the physics
join answers with the suction cell's grip check
(``step_sim.control.grip_check.CellGripFilter``). The env masks the faces a filter
refuses, and an item it refuses by every allowed face goes down the reject lane as it
arrives (a ``"removed"`` entry of the record, reason :data:`FILTERED_REASON`). An item the
filter offers only as a last resort goes down the lane from the buffer once no face of it
fits anywhere (reason :data:`STUCK_REASON`).

A :class:`SlotFilter` (``EnvConfig.slot_filter``) answers for an item where it stands: the
faces the cell can grasp from that belt slot (directly or through its staging table),
whatever the target. The env masks the others at that slot only; the item keeps its
faces for the slots it moves up to, and it never goes down the reject lane for it.
"""

from __future__ import annotations

from typing import Protocol

MAX_DIVERTED_IN_A_ROW = 1000
"""Items a ``face_filter`` may send down the reject lane in a row before the env says the
filter refuses everything (a ConfigError, not an endless draw)."""
FILTERED_REASON = "diverted: no face the cell can carry"
"""The ``"removed"`` reason of an item a ``face_filter`` sent down the reject lane."""
STUCK_REASON = "diverted: carried only as a last resort and fits nowhere"
"""The ``"removed"`` reason of an item the env sent down the reject lane from the buffer:
its ``face_filter`` offers it only as a last resort (:meth:`FaceFilter.last_resort`) and
no face of it has a position in the bin. A bin only fills, so it never will; left in the
buffer it would hold a conveyor slot until the bin closes."""


class FaceFilter(Protocol):
    """The faces an executing cell can carry an item by (the physics join's grip check,
    ``step_sim.control.grip_check.CellGripFilter``); the packing core only asks."""

    name: str
    """Recorded in the episode record's ``env`` block."""

    def allowed(self, item, faces: frozenset[str]) -> frozenset[str]:
        """Of ``faces`` (the env's allowed ones), those by which the cell can carry
        ``item`` (a :class:`~step_sim.packing.items.Item`): the answer may depend on the
        faces offered (the cell's last-resort carry, when none of them is carried at
        speed)."""
        ...

    def last_resort(self, item, faces: frozenset[str]) -> bool:
        """Whether the cell carries ``item`` by the faces :meth:`allowed` offers only as a
        last resort (a slow creep): the env sends such an item down the reject lane once
        it fits nowhere, rather than keep it waiting in the buffer."""
        ...


class SlotFilter(Protocol):
    """The faces an executing cell can grasp an item by where it stands on the belt (the
    physics join's reach check, ``step_sim.control.slot_reach.CellSlotReach``)."""

    name: str
    """Recorded in the episode record's ``env`` block."""

    def allowed_at(self, item, slot: int, faces: frozenset[str]) -> frozenset[str]:
        """Of ``faces`` (the ones the env would offer), those by which the cell can grasp
        ``item`` from belt slot ``slot`` (its buffer position)."""
        ...


def carriable_faces(faces: tuple[str, ...], face_filter: FaceFilter | None, item) -> frozenset[str]:
    """The faces of ``faces`` (the env's allowed ones) by which the cell can carry ``item``
    (all of them without a filter)."""
    allowed = frozenset(faces)
    return allowed if face_filter is None else allowed & face_filter.allowed(item, allowed)

"""The reject lane of a :class:`~step_sim.packing.env.PackingEnv` with a face filter: the
items that leave the stream or the buffer unplaced, and why.

:class:`RejectLane` is a part of the env (a mixin on its state: ``_state``, the stream
``_sampler``, the sizes cache ``_info``, the ``"removed"`` entries ``_withdrawn``, with the
env's ``_refresh``). An arriving item its ``face_filter`` refuses by every allowed face goes
down the lane as it arrives (:data:`~step_sim.packing.face_filter.FILTERED_REASON`); an
item the filter offers only as a last resort leaves the buffer once no offered face of it
has a position in the bin (:data:`~step_sim.packing.face_filter.STUCK_REASON`); the closed
loop's :meth:`~step_sim.packing.env_edits.ExecutionEdits.divert` sends one it could not do.
Each is a ``"removed"`` entry without block or time (:meth:`_to_lane`).
"""

from __future__ import annotations

import numpy as np

from step_sim.errors import ConfigError
from step_sim.packing.face_filter import (
    FILTERED_REASON,
    MAX_DIVERTED_IN_A_ROW,
    STUCK_REASON,
    carriable_faces,
)
from step_sim.packing.faces import FACES, N_FACES, placed_size
from step_sim.packing.items import Item, check_item_fits
from step_sim.packing.placement import NO_PROPOSAL


class RejectLane:
    """Item arrival through the face filter and the lane's entries (see module docstring)."""

    def _to_lane(self, item_id: int, reason: str) -> None:
        """The ``"removed"`` entry of an item that leaves unplaced (no block, no time)."""
        self._withdrawn.append(
            {"item": int(item_id), "after": len(self._state.placements), "block": None,
             "time_cost": 0.0, "reason": str(reason)}
        )  # fmt: skip

    def _draw(self) -> None:
        """The stream's next item joins the buffer; with a ``face_filter``, items the cell
        can carry by no allowed face go down the reject lane instead."""
        for _ in range(MAX_DIVERTED_IN_A_ROW):
            item = self._sampler.next()
            info = self._info.get(item.dims)
            if info is None:
                check_item_fits(item.dims, self.config.bin_size, self.config.faces)
                info = self._info[item.dims] = [placed_size(item.dims, f) for f in FACES]
            self._state.items.append(item)
            if self.cell_faces(item):
                self._state.buffer.append(item)
                return
            self._to_lane(item.id, FILTERED_REASON)
        raise ConfigError(
            f"face filter {self.config.face_filter.name!r} refused every face of "
            f"{MAX_DIVERTED_IN_A_ROW} items in a row"
        )

    def cell_faces(self, item: Item) -> frozenset[str]:
        """The allowed faces of ``item`` the cell can carry (all of them without a filter)."""
        return carriable_faces(self.config.faces, self.config.face_filter, item)

    def _divert_stuck(self, keys: np.ndarray) -> bool:
        """Send down the reject lane the buffer items the face filter offers only as a
        last resort whose offered faces have no position in the bin (``keys``: the
        proposals' keys before any mask), each replaced by the stream's next item, then
        refresh; False where there is none."""
        st, ff = self._state, self.config.face_filter
        faces = frozenset(self.config.faces)
        stuck = []
        for slot, item in enumerate(st.buffer):
            if not ff.last_resort(item, faces):
                continue
            offered = self.cell_faces(item)
            if all(
                keys[slot * N_FACES + fi] == NO_PROPOSAL
                for fi, face in enumerate(FACES)
                if face in offered
            ):
                stuck.append(item)
        if not stuck:
            return False
        for item in stuck:
            st.buffer.remove(item)
            self._to_lane(item.id, STUCK_REASON)
            self._draw()
        self._refresh()
        return True

    @property
    def filtered(self) -> list[int]:
        """Items the ``face_filter`` sent down the reject lane as they arrived."""
        return [int(w["item"]) for w in self._withdrawn if w["reason"] == FILTERED_REASON]

    @property
    def stuck(self) -> list[int]:
        """Items sent down the reject lane from the buffer: offered only as a last resort
        and fitting nowhere (``face_filter.STUCK_REASON``), in record order."""
        return [int(w["item"]) for w in self._withdrawn if w["reason"] == STUCK_REASON]

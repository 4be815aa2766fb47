"""The packing env's item arrival with a face filter: the stream's next item joins the
buffer unless the executing cell can carry it by none of the allowed faces, in which case
it goes down the reject lane (a ``"removed"`` entry of the record).

A mixin of :class:`step_sim.packing.env.PackingEnv`; it reads the env's ``config``,
``_sampler``, ``_state``, ``_info`` and ``_withdrawn``.
"""

from __future__ import annotations

from step_sim.errors import ConfigError
from step_sim.packing.faces import FACES, placed_size
from step_sim.packing.items import Item, check_item_fits

MAX_DIVERTED_IN_A_ROW = 1000
"""Items a ``face_filter`` may send down the reject lane in a row before the env says the
filter refuses everything (a ConfigError, not an endless draw)."""
FILTERED_REASON = "diverted: no face the cell can carry"
"""The ``"removed"`` reason of an item a ``face_filter`` sent down the reject lane."""


class FaceFiltering:
    """Item arrival through the env's ``face_filter`` (see module docstring)."""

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
            self._withdrawn.append(
                {"item": int(item.id), "after": len(self._state.placements), "block": None,
                 "time_cost": 0.0, "reason": FILTERED_REASON}
            )  # fmt: skip
        raise ConfigError(
            f"face filter {self.config.face_filter.name!r} refused every face of "
            f"{MAX_DIVERTED_IN_A_ROW} items in a row"
        )

    @property
    def filtered(self) -> list[int]:
        """Items the ``face_filter`` sent down the reject lane as they arrived."""
        return [int(w["item"]) for w in self._withdrawn if w["reason"] == FILTERED_REASON]

    def cell_faces(self, item: Item) -> frozenset[str]:
        """The allowed faces of ``item`` the cell can carry (all of them without a filter)."""
        allowed = frozenset(self.config.faces)
        filt = self.config.face_filter
        return allowed if filt is None else allowed & filt.allowed(item)

"""The edits of a caller that executes the env's placements elsewhere (the physics
closed loop, ``step_sim.bridge.closed_loop``): the grid learns what really happened.

:class:`ExecutionEdits` is a part of :class:`~step_sim.packing.env.PackingEnv` (a mixin on
its state: ``_state``, the ``"removed"`` entries ``_withdrawn``, the ``"obstacles"``
``_obstacles``, the forbidden item-faces ``_forbidden`` and the spots items are kept out
of ``_excluded``, with the env's ``_draw`` and ``_to_lane``
(:mod:`step_sim.packing.env_lane`), ``_refresh``, ``_obs`` and ``ended``). Each edit
re-derives the mask and returns ``(observation, terminated)``; none of them is part of a
snapshot (search runs on the grid alone). The record lists what they did
(:mod:`step_sim.packing.env_record`).
"""

from __future__ import annotations

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing.bin import BinState
from step_sim.packing.block_tops import on_block_top
from step_sim.packing.faces import FACES, N_FACES
from step_sim.packing.placement import NO_PROPOSAL
from step_sim.packing.placement_tool import footprint, on_spots


class ExecutionEdits:
    """``withdraw_last``, ``obstruct``, ``forbid``, ``exclude_spot`` and ``divert`` (see
    module docstring)."""

    def withdraw_last(
        self, bin_before: BinState, block=None, time_cost: float | None = None, reason: str = ""
    ):
        """Undo the grid effect of the last placement: the item did not end where planned.

        For a caller that executes placements elsewhere (physics) and finds the item off
        its planned pose. The bin becomes ``bin_before`` (a ``bin.copy()`` taken before that
        step), with the cells ``block = (lo, hi)`` marked as an obstacle where the item
        came to rest (None: it left the bin). The item stays consumed (it does not return
        to the buffer); the placement leaves ``placements`` and its cost ``total_time``, and
        the record lists it under ``"removed"`` (``time_cost``: what it cost, default its
        planned cost). Returns ``(observation, terminated)``. Not part of snapshots.
        """
        st = self._state
        if st is None or not st.placements:
            raise InvalidActionError("withdraw_last needs a placement to withdraw")
        if tuple(bin_before.size) != tuple(st.bin.size):
            raise ConfigError(f"bin_before has size {bin_before.size}, the env {st.bin.size}")
        pl = st.placements.pop()
        st.total_time -= pl.time_cost
        new = bin_before.copy()
        if block is not None:
            new.block(*block)
        st.bin = new
        cost = float(pl.time_cost if time_cost is None else time_cost)
        n = len(st.placements)
        entry = {
            "item": pl.item,
            "after": n,
            "block": None if block is None else [[int(v) for v in c] for c in block],
            "time_cost": cost,
            "reason": str(reason),
        }
        # items a face filter diverted as they arrived in the withdrawn step came after
        # this item left: they follow its entry, at the same count of placements
        late = [dict(w, after=n) for w in self._withdrawn if w["after"] > n]
        self._withdrawn = [w for w in self._withdrawn if w["after"] <= n] + [entry] + late
        self._refresh()
        return self._obs(), self.ended()

    def obstruct(self, block, item_id: int, reason: str = ""):
        """Mark the cells ``block = (lo, hi)`` occupied by an obstacle now, for a placed item
        that physics moved after its placement (knocked, or settled tilted): the grid keeps
        the item placed as planned (its volume counts, its cells stay full) and also holds
        where it really is, so later plans do not aim at the space it took. The record
        lists it under ``"obstacles"`` (``{"item", "after", "block", "reason"}``). Returns
        ``(observation, terminated)``. Not part of snapshots."""
        st = self._state
        placed = {p.item for p in st.placements}
        if int(item_id) not in placed:
            raise InvalidActionError(
                f"item {item_id} is not placed; obstruct takes a placed item ({sorted(placed)})"
            )
        lo, hi = block
        st.bin.block(lo, hi)
        self._obstacles.append(
            {"item": int(item_id), "after": len(st.placements),
             "block": [[int(v) for v in lo], [int(v) for v in hi]], "reason": str(reason)}
        )  # fmt: skip
        self._refresh()
        return self._obs(), self.ended()

    def forbid(self, item_id: int, face: str):
        """Mask item ``item_id`` by ``face`` from now to the end of the episode.

        For a caller whose executor cannot carry out an item-face where the item stands
        (no grasp, no collision-free path), found before the item moved: it restores the
        snapshot taken before that step and forbids the pair, so the policy decides again
        among what can be done. Returns ``(observation, terminated)``.
        """
        if face not in FACES:
            raise ConfigError(f"unknown face {face!r}; allowed: {', '.join(FACES)}")
        self._forbidden.add((int(item_id), face))
        self._refresh()
        return self._obs(), self.ended()

    def exclude_spot(self, item_id: int, position, size):
        """Keep item ``item_id`` off the footprint of ``size`` at ``position`` (x, y, ...:
        a placement's front-left-bottom cell and placed size) from now to the end of the
        episode, by every face: no proposal of it overlaps that footprint.

        For a caller whose executor grasped the item in planning but found no carry to
        that target (an arm link, the plate or a cup meets a neighbour or a wall on the
        way down), found before the item moved: it restores the snapshot taken before that
        step and excludes the spot, so the placement module proposes the item elsewhere
        (the best position it scores off the spot: ``propose_excluding``; a module without
        it masks the item-faces it would put there) and the policy decides again. The
        face stays offered. Returns ``(observation, terminated)``.
        """
        if int(item_id) not in {it.id for it in self._state.items}:
            raise InvalidActionError(f"item {item_id} was not drawn this episode")
        if len(position) < 2 or len(size) < 2:
            raise ConfigError(
                f"position {position!r} and size {size!r} must give x and y in grid cells"
            )
        self._excluded.setdefault(int(item_id), set()).add(footprint(position, size))
        self._refresh()
        return self._obs(), self.ended()

    def _keep_off_spots(self, rows, keys) -> None:
        """Replace, in place, the proposals (``rows``, ``keys``: one per action) that put a
        buffer item on a spot :meth:`exclude_spot` keeps it off, and then those that rest
        a footprint narrower than ``config.block_top_min_y`` cells along y on a keep-out
        block's top (:mod:`step_sim.packing.block_tops`), which keep off the blocks too."""
        min_y, tops = self.config.block_top_min_y, self._block_tops
        blocks = frozenset(spot for spot, _ in tops)
        for slot, item in enumerate(self._state.buffer):
            spots = frozenset(self._excluded.get(item.id, ()))
            for fi in range(N_FACES):
                a = slot * N_FACES + fi
                if spots and keys[a] != NO_PROPOSAL and on_spots(spots, rows[a, 3:5], rows[a, :2]):
                    self._propose_off(rows, keys, a, self._info[item.dims][fi], spots)
                if (
                    tops
                    and keys[a] != NO_PROPOSAL
                    and rows[a, 1] < min_y
                    and on_block_top(tops, rows[a])
                ):
                    self._propose_off(rows, keys, a, self._info[item.dims][fi], spots | blocks)

    def _propose_off(self, rows, keys, a: int, size, spots: frozenset) -> None:
        """Action ``a``'s proposal: the module's best for ``size`` off ``spots``
        (``propose_excluding``), or masked where the module has none."""
        alt = getattr(self.placement, "propose_excluding", None)
        if alt is None:
            keys[a] = NO_PROPOSAL
        else:
            rows[a], keys[a] = alt(self._state.bin, size, spots)

    def divert(self, item_id: int, reason: str = ""):
        """Take item ``item_id`` out of the buffer unplaced (a reject lane: the cell cannot
        handle it by any face); the next item of the stream takes its slot. The record
        lists it under ``"removed"`` (no block, no time). Returns ``(observation,
        terminated)``."""
        st = self._state
        slots = [i for i, it in enumerate(st.buffer) if it.id == int(item_id)]
        if not slots:
            held = [it.id for it in st.buffer]
            raise InvalidActionError(f"item {item_id} is not in the buffer (it holds {held})")
        del st.buffer[slots[0]]
        self._to_lane(item_id, reason)
        self._draw()
        self._refresh()
        return self._obs(), self.ended()

    @property
    def forbidden(self) -> set[tuple[int, str]]:
        """The (item id, face) pairs :meth:`forbid` masked this episode."""
        return set(self._forbidden)

    @property
    def excluded(self) -> dict[int, set[tuple[int, int, int, int]]]:
        """Item id -> the footprints ``(x0, y0, x1, y1)`` :meth:`exclude_spot` keeps it
        off."""
        return {i: set(s) for i, s in self._excluded.items()}

    @property
    def withdrawn(self) -> list[dict]:
        """The ``"removed"`` entries of :meth:`withdraw_last` calls (record order)."""
        return [dict(w) for w in self._withdrawn]

    @property
    def obstacles(self) -> list[dict]:
        """The ``"obstacles"`` entries of :meth:`obstruct` calls (record order)."""
        return [dict(o) for o in self._obstacles]

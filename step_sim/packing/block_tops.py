"""Narrow items kept off the tops of the bin's keep-out blocks.

In the whole bin (``step_sim.bins``) the two bottom layers of the 2 x 2 columns at the
robot's near corners are filled blocks the arm cannot reach tool-down. Boxes rest on
them, but a narrow one set down there often cannot be: the arm refused 44 of the 184
top-face placements on a block's top (z = 2) whose footprint was 1-2 cells along y
(24 %; every row of the whole-bin stores of rounds 6, 7c and 8 and of the tuning seed),
against 3 of 125 with a footprint 3 cells along y, and 183 of 11,463 top-face placements
anywhere else (1.6 %). The refusals were arm collisions on the way down, with the front or a
side wall (plate, cups, forearm) or with the box beside it. A refusal costs no box (the grid
decides again) but counts as a decision; an env with ``block_top_min_y`` proposes such
a footprint elsewhere, off the blocks and the item's excluded spots, in the same pass as
it moves an item off a spot the cell could not reach
(:meth:`~step_sim.packing.env.PackingEnv.exclude_spot`, ``ExecutionEdits._keep_off_spots``).
Numpy only.
"""

from __future__ import annotations

from step_sim.packing.placement_tool import on_spots


def block_tops(keep_out) -> list[tuple[tuple[int, int, int, int], int]]:
    """Per keep-out block ``(lo, hi)``: its footprint ``(x0, y0, x1, y1)`` and top ``z1``."""
    return [((lo[0], lo[1], hi[0], hi[1]), hi[2]) for lo, hi in keep_out]


def on_block_top(tops, row) -> bool:
    """Whether the proposal ``row`` (size x, y, z, position x, y, z, ...) rests on the top
    of one of ``tops`` (:func:`block_tops`)."""
    pos, size = row[3:6], row[:2]
    return any(int(pos[2]) == z and on_spots((spot,), pos, size) for spot, z in tops)

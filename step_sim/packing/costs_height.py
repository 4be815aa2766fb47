"""The cost table's optional target-height term (``step-sim.costs/1``, read by ``TableCost``).

Every calibration trial places its box on the floor of an empty bin, while an episode's
arm places onto stacks: a target higher in the bin is a shorter descent, and the arm
starts from the last place pose rather than from home. ``step-sim calibrate --height-for
TABLE --height-from STORE ...`` (``step_sim.calibrate.height``) fits, on closed-loop
episode actions that ended on target, the measured seconds minus the table's planned
seconds against the target cell's height ``z`` (cells above the bin floor)::

    "height": {"offset": 2.35, "per_cell": -0.39,
               "ci95": {"offset": [..], "per_cell": [..]}, "n": 3823,
               "heldout": {...}, "source": {...}}

An action whose placement lands at height ``z`` gets ``offset + per_cell * z`` on top of
the face x surface mean and the slot term; a cost asked without a position gets none. A
total below zero is clipped to zero. The term needs the placement, so a table with it is
position dependent: the env asks it per action, at the placement module's proposal.
"""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.checks import MAX_SECONDS, number
from step_sim.errors import RecordError


@dataclass(frozen=True)
class HeightTerm:
    """Seconds added to an action by the height of its target cell."""

    offset: float
    """Seconds added at the bin floor (z = 0), signed."""
    per_cell: float
    """Seconds added per cell of target height, signed (negative: higher is faster)."""

    def add(self, z: int | None) -> float:
        """The addend for a placement at height ``z`` (0 without a position)."""
        return 0.0 if z is None else self.offset + self.per_cell * float(z)


def height_term(data: dict) -> HeightTerm | None:
    """The table's ``height`` block as a :class:`HeightTerm`; None if the table has none."""
    block = data.get("height")
    if block is None:
        return None
    if not isinstance(block, dict) or "offset" not in block or "per_cell" not in block:
        raise RecordError("cost table 'height' needs 'offset' and 'per_cell' (seconds)")
    return HeightTerm(
        number(
            block["offset"],
            "cost table height.offset",
            -MAX_SECONDS,
            MAX_SECONDS,
            error=RecordError,
        ),
        number(
            block["per_cell"],
            "cost table height.per_cell",
            -MAX_SECONDS,
            MAX_SECONDS,
            error=RecordError,
        ),  # fmt: skip
    )

"""The typed outcome of one executed action.

The executor sets an :class:`Outcome` where the failure happens (the IK that did not
converge, the collision check that fired, the grasp monitor that saw the box slip), and
a free-text reason beside it for people. Metrics count the enum, never the text. The
record's old ``"status"`` string is derived from the outcome and the reason
(:func:`status_text`: "placed", "placed: <reason>" for a box released off its target,
"failed: <reason>" otherwise), so readers of older records keep working;
:func:`legacy_outcome` maps such a status back to an outcome for records written before
the enum existed.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

from step_sim.errors import unknown_name

if TYPE_CHECKING:
    from step_sim.control.speed import SpeedLevel


class Outcome(StrEnum):
    """How one action ended (the value is what the record stores)."""

    PLACED = "placed"
    """Released and settled within the executor's ``fallen_mm`` / ``tipped_deg``."""
    OFF_TARGET = "off_target"
    """Released, but settled farther than ``fallen_mm`` from the planned pose."""
    TIPPED = "tipped"
    """Released, but settled tilted beyond ``tipped_deg``."""
    OUTSIDE = "outside"
    """The box ended outside the bin (set by the join, which sees the bin)."""
    NOT_GRASPABLE = "not_graspable"
    """No grasp of the face exists where the box stands, and no staging turn helps."""
    WEAK_GRIP = "weak_grip"
    """The cups that fit the face cannot hold the box even at the slowest level (the load
    check's safety factor below ``MIN_CARRY_FACTOR``): the cell does not try."""
    NO_SEAL = "no_seal"
    """The cups touched the face but none sealed."""
    SUCTION_LOST = "suction_lost"
    """The grasp monitor saw the held box slip, turn, lag the tool or lose its cups."""
    COLLISION = "collision"
    """Every plan found made the arm or the gripper hit the cell."""
    IK_FAILED = "ik_failed"
    """A pose of every plan found was out of reach (IK did not converge)."""
    NO_PATH = "no_path"
    """No continuous joint path (branch jump), or none from the grasp to the target."""

    @property
    def on_target(self) -> bool:
        """True only for :attr:`PLACED`."""
        return self is Outcome.PLACED

    @property
    def planning(self) -> bool:
        """The failure of a plan (no grasp, no seal, no path, IK, collision), found
        before the box was carried."""
        return self in _PLANNING

    @property
    def released(self) -> bool:
        """The executor let go of the box at its target (placed, off target, tipped)."""
        return self in (Outcome.PLACED, Outcome.OFF_TARGET, Outcome.TIPPED)


_PLANNING = frozenset(
    (
        Outcome.NOT_GRASPABLE,
        Outcome.WEAK_GRIP,
        Outcome.NO_SEAL,
        Outcome.COLLISION,
        Outcome.IK_FAILED,
        Outcome.NO_PATH,
    )
)


@dataclass(frozen=True)
class Attempt:
    """How one attempt of an action ended: released at the target (``outcome`` PLACED,
    the timings filled) or failed (another outcome, its ``reason``)."""

    outcome: Outcome
    """PLACED: the box was released at its target (how it settled is checked after)."""
    reason: str = ""
    """Why it failed, for people."""
    fatal: bool = False
    """A failure no retry at a slower level helps (the action stops)."""
    level_used: SpeedLevel | None = None
    """A failed carry: the level the box was carried at (the retry goes one slower)."""
    t_release: float = 0.0
    """Cell time of the release."""
    transport_s: float = 0.0
    """Grasp established -> release."""
    reorient_s: float = 0.0
    """The timed wrist reorientation plus any staging detour."""
    level: int = 0
    """Index of the speed level the box was carried at."""
    safety_factor: float = 0.0
    """The load check's safety factor at that level (0: the check was off)."""
    slowed: bool = False
    """The grasp monitor slowed the carry down."""

    @property
    def ok(self) -> bool:
        """The box was released at its target."""
        return self.outcome is Outcome.PLACED

    @classmethod
    def failed(cls, outcome: Outcome, reason: str, fatal: bool = False, level_used=None) -> Attempt:
        return cls(outcome, reason, fatal, level_used)


def parse_outcome(value: str | Outcome) -> Outcome:
    """The outcome named ``value``; an unknown name raises UnknownNameError."""
    if isinstance(value, Outcome):
        return value
    try:
        return Outcome(value)
    except ValueError:
        raise unknown_name("outcome", value, [o.value for o in Outcome]) from None


def status_text(outcome: Outcome, reason: str, released: bool | None = None) -> str:
    """The record's legacy ``status`` string for an outcome and its reason.

    ``released`` (default: ``outcome.released``) chooses "placed: ..." over "failed: ..."
    for outcomes the join sets after the fact (a released box that ended outside).
    """
    if outcome is Outcome.PLACED:
        return "placed"
    was_released = outcome.released if released is None else released
    head = "placed" if was_released else "failed"
    return f"{head}: {reason or outcome.value}"


# (substring of a legacy status, outcome), first match wins
_LEGACY = (
    ("outside the bin", Outcome.OUTSIDE),
    ("placed: tipped", Outcome.TIPPED),
    ("placed: off target", Outcome.OFF_TARGET),
    ("not graspable", Outcome.NOT_GRASPABLE),
    ("no cup sealed", Outcome.NO_SEAL),
    ("suction lost", Outcome.SUCTION_LOST),
    ("arm collision", Outcome.COLLISION),
    ("IK:", Outcome.IK_FAILED),
    ("branch jump", Outcome.NO_PATH),
    ("no path", Outcome.NO_PATH),
)


def legacy_outcome(status: str) -> Outcome:
    """Best reading of a pre-enum record's ``status`` text (old records only)."""
    if status == "placed":
        return Outcome.PLACED
    for text, outcome in _LEGACY:
        if text in status:
            return outcome
    return Outcome.OFF_TARGET if status.startswith("placed") else Outcome.NO_PATH

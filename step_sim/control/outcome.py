"""The typed outcome of one executed action.

The executor sets an :class:`Outcome` where the failure happens (the IK that did not
converge, the collision check that fired, the grasp monitor that saw the box slip), and
a free-text reason beside it for people. Metrics count the enum, never the text. The
record's old ``"status"`` string is derived from the outcome and the reason
(:func:`status_text`: "placed", "placed: <reason>" for a box released off its target,
"failed: <reason>" otherwise), so readers of older records keep working;
:func:`legacy_outcome` reads the outcome of a record written before the enum existed
from its status, exactly, format by format.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from enum import StrEnum
from typing import TYPE_CHECKING

from step_sim.errors import RecordError, unknown_name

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
    a_tool: float = 0.0
    """Tool acceleration bound (m/s^2) of the carry: the level's, load-tailored between
    rungs or a creep below the bottom rung (``speed.creep``)."""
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


# The statuses records carried before the outcome existed, format by format: what the
# executor wrote (a head, then the last attempt's reason, then the first attempt's if it
# differed) and the note the join added to an action it withdrew from the grid.
_XYZ = r"\[-?\d+(?:\.\d+)?(?:, -?\d+(?:\.\d+)?){2}\]"
_PLAN = (
    rf"(?:grasp|carry): (?:IK: \d+ mm / \d+ deg off at {_XYZ}|branch jump \d+\.\d\d rad at {_XYZ}"
    rf"|arm collision at {_XYZ}(?: \([^()]*\))?)"
)
"""A pick plan's failure: its stage and the mover's reason."""
_REASONS = (
    (
        r"face (?:top|front|back|left|right) not graspable"
        rf"(?: here and no staging turn makes it graspable(?: \(staging: {_PLAN}\))?"
        rf"(?: \(direct plan: {_PLAN}\))?|, even after staging(?: \({_PLAN}\))?"
        r"| and no staging turn works)",
        Outcome.NOT_GRASPABLE,
    ),
    (r"no cup sealed (?:on the face|while staging)", Outcome.NO_SEAL),
    (
        r"suction lost \((?:slip \d+ mm|slip \d+ deg|\d+ cups in contact"
        r"|box lags tool by \d+\.\d\d m/s)\) (?:at level \d+|while staging)",
        Outcome.SUCTION_LOST,
    ),
    (r"no path from the grasp to the bin", Outcome.NO_PATH),
)
"""(pattern of an attempt's failure reason, its outcome). Of a status's last and first
failure, the one whose format is listed first decides: the order in which the substring
reading that came before this one found them, kept so that every record reads as it did."""
_OUTSIDE_NOTE = "outside the bin: removed from the cell"
_JOIN_NOTES = (
    rf"{_OUTSIDE_NOTE}|in the bin: obstacle \(\d+, \d+, \d+\)\.\.\(\d+, \d+, \d+\)"
    r"|in the bin, outside the grid|box removed from the cell"
)
"""The join's note on an action it withdrew: the box left the cell (outcome OUTSIDE), or
became an obstacle in the bin, or sat in the bin outside the grid."""
_REASON = "|".join(f"(?:{pattern})" for pattern, _ in _REASONS)
_LEGACY_STATUS = re.compile(
    rf"placed|(?:placed: (?P<released>tipped \d+ deg|off target by \d+ mm)"
    rf"|failed: (?P<last>{_REASON})(?: \(first failure: (?P<first>{_REASON})\))?)"
    rf"(?: \((?P<note>{_JOIN_NOTES})\))?"
)
LEGACY_FORMATS = (
    "placed",
    "placed: tipped <n> deg [note]",
    "placed: off target by <n> mm [note]",
    "failed: <reason> [(first failure: <reason>)] [note]",
)
"""The formats :func:`legacy_outcome` reads (a reason: face <f> not graspable ..., no cup
sealed ..., suction lost (...) at level <n> / while staging, no path from the grasp to the
bin; a note: the join's (outside the bin: ...), (in the bin: ...), (box removed ...))."""


def legacy_outcome(status: str) -> Outcome:
    """The outcome of a record written before the outcome existed, from its ``status``:
    one of :data:`LEGACY_FORMATS`, read exactly (a status of any other format is a
    RecordError naming it). The join's note that the box left the bin makes it OUTSIDE;
    a failure is its last attempt's reason, unless the first attempt's reason comes
    earlier in the order of the failure formats."""
    m = _LEGACY_STATUS.fullmatch(status)
    if m is None:
        raise RecordError(
            f"action status {status!r} is not one of the formats written before the "
            f"outcome existed ({'; '.join(LEGACY_FORMATS)}), and the action has no 'outcome'"
        )
    if m["note"] == _OUTSIDE_NOTE:
        return Outcome.OUTSIDE
    if m["released"] is not None:
        return Outcome.TIPPED if m["released"].startswith("tipped") else Outcome.OFF_TARGET
    if m["last"] is None:
        return Outcome.PLACED
    return _REASONS[min(_rank(m["last"]), _rank(m["first"] or m["last"]))][1]


def _rank(reason: str) -> int:
    """The index in ``_REASONS`` of the format of ``reason`` (one of them, as matched)."""
    return next(i for i, (pattern, _) in enumerate(_REASONS) if re.fullmatch(pattern, reason))

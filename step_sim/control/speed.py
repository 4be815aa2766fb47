"""The speed-level ladder, fastest first.

A level bounds the tool's Cartesian acceleration and speed (and scales the joint
limits) for the loaded part of a motion (lift, reorient, transport, place). Unloaded
approach moves always run at level 0. After a suction failure the executor re-picks
the box at the next slower level. The ladder halves the tool acceleration per level:
the inertial load on the seal is m * (g + a), so each step down cuts the dynamic part
of the load in half. Level 0 (30 m/s^2, 2.5 m/s) is near what an IRB 2600 can reach
with a 20 kg payload (the datasheet lists TCP speeds up to ~2.5 m/s class for this size,
accelerations are not published); the slowest two (1.9 and 0.95 m/s^2) are cautious
"gentle" moves. The bottom rung is there for heavy boxes gripped far above their centre of
mass: a 9.9 kg box of 5x5x4 cells on six taped cups (45 % seal) reaches safety factor
0.96 at 1.9 m/s^2 in the load model (the peel moment of the sideways acceleration, the
centre of mass 158 mm below the plate) and 1.34 at 0.95 m/s^2; without the rung such
boxes were refused by every face and diverted. The load check uses it only for a grip
below factor 1 at 1.9 m/s^2 (``load.choose_level``); retries step down into it.
"""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.errors import ConfigError


@dataclass(frozen=True)
class SpeedLevel:
    """One rung of the ladder."""

    index: int
    """Position in the ladder, 0 = fastest."""
    a_tool: float
    """Tool (suction site) acceleration bound while loaded (m/s^2)."""
    v_tool: float
    """Tool speed bound while loaded (m/s)."""
    joint_scale: float
    """Factor on the joint velocity/acceleration limits (0, 1]."""


SPEED_LADDER: tuple[SpeedLevel, ...] = (
    SpeedLevel(0, 30.0, 2.5, 1.0),
    SpeedLevel(1, 15.0, 2.0, 1.0),
    SpeedLevel(2, 7.5, 1.5, 0.8),
    SpeedLevel(3, 3.75, 1.0, 0.6),
    SpeedLevel(4, 1.9, 0.6, 0.4),
    SpeedLevel(5, 0.95, 0.4, 0.3),
)


def speed_level(index: int) -> SpeedLevel:
    """The ladder rung ``index`` (0 = fastest); out of range raises ConfigError."""
    if not 0 <= index < len(SPEED_LADDER):
        raise ConfigError(f"speed level {index} out of range; allowed: 0..{len(SPEED_LADDER) - 1}")
    return SPEED_LADDER[index]


def slower(level: SpeedLevel) -> SpeedLevel | None:
    """The next slower rung, or None at the bottom of the ladder."""
    nxt = level.index + 1
    return SPEED_LADDER[nxt] if nxt < len(SPEED_LADDER) else None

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

Below the bottom rung is the **creep** (:func:`creep`): for a grip that misses safety
factor 1 even at 0.95 m/s^2 (the heaviest boxes, 40 cm cubes of 12.4 kg, on a taped or
labelled top: factor 0.96 / 0.70 there, 1.67 / 1.23 at rest), the load check lowers the
tool acceleration to the largest value, down to :data:`CREEP_A_TOOL`, at which the grip
reaches it. A payload-adapted acceleration is how an industrial controller carries a heavy
load (ABB's motion control scales acceleration to the identified payload). The grid is
offered such boxes with ``EpisodeSpec.cell_creep`` (on by default; without it they have
no face the cell carries and go down the reject lane, 1.4 % of the stream); the
creep carries are measured in ``experiments/results/creep_trials.md``, and a grip that
seals weaker than predicted creeps too, rather than being let go after the seal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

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


CREEP_A_TOOL = 0.2
"""Lowest tool acceleration (m/s^2) of a creep carry. Chosen by the stream: of 2,000 items
of the default stream (seed 0), 64 have a top face no grip carries at 0.95 m/s^2 with
factor 1, 22 at 0.6-0.3 m/s^2 and none at 0.2 (and 27 / 9 / 0 have no face at all)."""


def creep(a_tool: float) -> SpeedLevel:
    """A carry below the bottom rung at tool acceleration ``a_tool`` (``CREEP_A_TOOL`` up to
    the bottom rung's): it keeps the bottom rung's index (a retry has nowhere slower to go)
    and scales its speed and joint limits by the power law of the ladder's last halving
    (0.6 -> 0.4 m/s and 0.4 -> 0.3 for 1.9 -> 0.95 m/s^2), so the speed stays positive."""
    slow, above = SPEED_LADDER[-1], SPEED_LADDER[-2]
    if not CREEP_A_TOOL - 1e-12 <= a_tool <= slow.a_tool:
        raise ConfigError(
            f"creep acceleration {a_tool} m/s^2 outside {CREEP_A_TOOL}..{slow.a_tool}"
        )
    ratio = a_tool / slow.a_tool
    octave = np.log(above.a_tool / slow.a_tool)
    v_pow = np.log(above.v_tool / slow.v_tool) / octave
    j_pow = np.log(above.joint_scale / slow.joint_scale) / octave
    return SpeedLevel(
        slow.index,
        float(a_tool),
        float(slow.v_tool * ratio**v_pow),
        float(slow.joint_scale * ratio**j_pow),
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

"""Speed from the load: the fastest speed level at which a grip holds with a safety factor.

The load on the seal of a held box of mass m is the force m (g + a) at the box's centre
of mass, a being the tool acceleration (bounded by the level's ``a_tool``). Split at the
cups' centroid into

- a pull normal to the plate, shared by the sealed cups, plus the **peel moment** of the
  force about the centroid (an off-centre grip, or a side grip with the centre of mass
  half the box depth away from the face), distributed linearly over the cups, so the cup
  on the far side carries more (the lever rule used for suction-gripper design);
- a shear in the plate plane, held by friction mu * (vacuum force - pull).

A level passes when, for every acceleration direction and every tool orientation of the
loaded path, ``S * (cup load) <= cup force`` for each cup and ``S * shear <= mu * (total
force - pull)``, with the vendor safety factor ``S``: Schmalz ("Vacuum Components"
catalogue, design of vacuum grippers, load cases I-III) and Piab both require S >= 1.5
and recommend **S = 2** for horizontal gripping, more for porous or rough surfaces and
for vertical gripping (shear, load case III). Cardboard is porous and side faces are held
in shear, so S = 2 is the default here and the friction coefficient is the catalogue's
0.5 for rough dry surfaces (below the simulated rubber-on-board 0.8, a margin of its own).

The cup forces are what the vacuum actually achieves on each cup (``per-cup vacuum
switches`` in a real cell: the seal model's force per cup), so a face that seals on
fewer cups, or a labelled face that leaks, gets a slower level. Where no level reaches S
the slowest one is used and :attr:`LevelChoice.factor` says what it reaches.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from step_sim.control.speed import CREEP_A_TOOL, SPEED_LADDER, SpeedLevel, creep
from step_sim.errors import ConfigError

G = np.array([0.0, 0.0, -9.81])
"""Gravity (m/s^2), world frame."""
SAFETY_FACTOR = 2.0
"""Schmalz / Piab vacuum-gripper design practice: S >= 1.5, 2 recommended (see above)."""
MIN_CARRY_FACTOR = 1.0
"""Safety factor a grip must reach at the slowest level to be carried at all. Below it
the load check says the cups cannot hold the box through the carry's accelerations (the
model's detach matches the suction rig within 10-25 %, control/load.py's table in
experiments/results/physics_episodes.md): the cell does not lift it and the grid is
asked for another face or item. Between it and SAFETY_FACTOR the box is carried at the
slowest level and the record says what factor it reached."""
FRICTION_MU = 0.5
"""Cup-on-cardboard friction used for planning (Schmalz: ~0.5 for rough, dry surfaces)."""

CUP_LIP_RADIUS_M = 0.020
"""Lip radius of the 40 mm cups (assets/suction_gripper/suction_gripper.xml)."""

_DIRECTIONS = np.array([d for d in itertools.product((-1.0, 0.0, 1.0), repeat=3) if any(d)], float)
_DIRECTIONS /= np.linalg.norm(_DIRECTIONS, axis=1, keepdims=True)
"""26 acceleration directions (faces, edges and corners of a cube) as the worst-case set."""


@dataclass(frozen=True)
class Grip:
    """A box held by the plate, in the tool (suction-site) frame: +z out of the cups."""

    mass_kg: float
    """Box mass."""
    com: np.ndarray
    """Box centre of mass in the tool frame (m)."""
    cups_xy: np.ndarray
    """(n, 2) positions of the sealed cups in the tool frame (m)."""
    cup_force_n: np.ndarray
    """(n,) holding force of each sealed cup (N): ideal force times seal efficiency."""

    def __post_init__(self) -> None:
        if self.mass_kg <= 0:
            raise ConfigError(f"box mass must be positive, got {self.mass_kg}")
        if len(self.cups_xy) != len(self.cup_force_n):
            raise ConfigError(
                f"{len(self.cups_xy)} cup positions but {len(self.cup_force_n)} cup forces"
            )


def _plate_loads(grip: Grip, orientations, accel) -> np.ndarray:
    """(k * a, 3) force (N) the box exerts on the plate, in the tool frame, for each of the
    k tool orientations (rows ordered by orientation) and a accelerations (world)."""
    acc = np.atleast_2d(np.asarray(accel, float))
    # the cups apply m (a - g) to the box; the box exerts the opposite on the plate
    w = -(grip.mass_kg * (acc - G))
    Rs = np.asarray(orientations, float).reshape(-1, 3, 3)
    return (w @ Rs).reshape(-1, 3)  # w R per orientation: R^T load, tool frame


def _cup_loads(grip: Grip, f: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(per-cup normal load (N, n), pull (N,), shear (N,)) of plate loads ``f`` (N, 3)."""
    xy = np.asarray(grip.cups_xy, float)
    n = len(xy)
    c = xy.mean(axis=0)
    pull = f[:, 2]  # the plate is pulled off along +z (out of the cups, into the box)
    arm = np.asarray(grip.com, float) - np.array([c[0], c[1], 0.0])
    # moment about the cup centroid, arm x f (x and y components: the peel)
    m_x = arm[1] * f[:, 2] - arm[2] * f[:, 1]
    m_y = arm[2] * f[:, 0] - arm[0] * f[:, 2]
    d = xy - c
    # lever rule: cup tensions t_i = pull / n + alpha d_x + beta d_y balance the moment;
    # each lip is a ring of radius CUP_LIP_RADIUS_M (second moment r^2 / 2 per unit force),
    # so one cup or one row still resists a moment, by its own lip
    ring = n * CUP_LIP_RADIUS_M**2 / 2.0
    jx, jy = float((d[:, 0] ** 2).sum()) + ring, float((d[:, 1] ** 2).sum()) + ring
    alpha, beta = (-m_y / jx)[:, None], (m_x / jy)[:, None]
    per_cup = pull[:, None] / n + alpha * d[:, 0] + beta * d[:, 1]
    per_cup += CUP_LIP_RADIUS_M * np.hypot(alpha, beta)
    return per_cup, pull, np.hypot(f[:, 0], f[:, 1])


def _spare(grip: Grip, f: np.ndarray, factor: float) -> np.ndarray:
    """(N,) smallest spare force (N) under plate loads ``f``; -inf: no cup sealed."""
    if len(grip.cup_force_n) == 0:
        return np.full(len(f), -np.inf)
    per_cup, pull, shear = _cup_loads(grip, f)
    cap = np.asarray(grip.cup_force_n, float)
    normal_spare = (cap - factor * np.maximum(per_cup, 0.0)).min(axis=1)
    shear_spare = FRICTION_MU * (cap.sum() - factor * np.maximum(pull, 0.0)) - factor * shear
    return np.minimum(normal_spare, shear_spare)


def margin(grip: Grip, R_tool: np.ndarray, accel: np.ndarray, factor: float) -> np.ndarray:
    """Smallest spare force (N) of the grip under each acceleration of ``accel`` ((3,) or
    (k, 3), world, m/s^2) at tool orientation ``R_tool``; negative = the safety factor is
    not met (-inf: no cup sealed)."""
    return _spare(grip, _plate_loads(grip, [R_tool], accel), factor)


def holds(grip: Grip, orientations: Sequence[np.ndarray], a_tool: float, factor: float) -> float:
    """Worst :func:`margin` (N) over the orientations and 26 directions of ``a_tool``."""
    return float(_spare(grip, _plate_loads(grip, orientations, a_tool * _DIRECTIONS), factor).min())


MAX_FACTOR = 10.0
"""Cap of :func:`reached_factor` (a grip that holds 10 times its load counts as 10)."""


def reached_factor(grip: Grip, orientations: Sequence[np.ndarray], a_tool: float) -> float:
    """Largest safety factor (0..``MAX_FACTOR``) at which the grip holds under ``a_tool``.

    Every spare force of :func:`_spare` is ``capacity - S * load`` with a load that does
    not depend on S (a cup's normal load; the shear plus mu times the pull against mu
    times the whole vacuum force), so the largest S is the smallest capacity / load ratio
    over the cups, orientations and directions: exact, where a bisection on
    :func:`holds` costs 15 evaluations."""
    if len(grip.cup_force_n) == 0:
        return 0.0
    per_cup, pull, shear = _cup_loads(grip, _plate_loads(grip, orientations, a_tool * _DIRECTIONS))
    cap = np.asarray(grip.cup_force_n, float)
    best = MAX_FACTOR
    normal = np.maximum(per_cup, 0.0)
    loaded = normal > 0
    if loaded.any():
        best = min(best, float((np.broadcast_to(cap, normal.shape)[loaded] / normal[loaded]).min()))
    shear_load = FRICTION_MU * np.maximum(pull, 0.0) + shear
    if (shear_load > 0).any():
        best = min(best, float(FRICTION_MU * cap.sum() / shear_load.max()))
    return max(best, 0.0)


@dataclass(frozen=True)
class LevelChoice:
    """The level a grip is carried at and why."""

    level: SpeedLevel
    """Fastest level whose worst case meets the factor (or the slowest level)."""
    factor: float
    """Safety factor the chosen level reaches (the largest S with margin >= 0)."""
    static_factor: float
    """Safety factor at rest (gravity only)."""


def first_level(
    grip: Grip,
    orientations: Sequence[np.ndarray],
    factor: float = SAFETY_FACTOR,
    ladder: Sequence[SpeedLevel] = SPEED_LADDER,
) -> tuple[int, float]:
    """(index of the fastest rung whose worst case meets ``factor``, its spare force in
    N): a cheap ranking of grasp candidates (len(ladder) and the slowest rung's spare
    force when none meets it). :func:`choose_level` picks the carry itself."""
    spare = -np.inf
    for idx, lv in enumerate(ladder):
        spare = holds(grip, orientations, lv.a_tool, factor)
        if spare >= 0:
            return idx, spare
    return len(ladder), spare


def choose_level(
    grip: Grip,
    orientations: Sequence[np.ndarray],
    factor: float = SAFETY_FACTOR,
    start: int = 0,
    ladder: Sequence[SpeedLevel] = SPEED_LADDER,
    continuous: bool = True,
) -> LevelChoice:
    """Fastest level at index >= ``start`` whose worst case meets ``factor``, of the
    ladder's rungs but the bottom one; where none does, the slowest of them if the grip
    reaches ``MIN_CARRY_FACTOR`` there, else the bottom rung (a reserve for heavy boxes
    held far above their centre of mass; ``start`` at it: the bottom rung), and where the
    grip misses ``MIN_CARRY_FACTOR`` even there, the fastest creep below it that reaches
    it (``speed.creep``, the default ladder only; the factor says when none does).

    ``continuous``: where a rung passes and the faster rung above it (still >= ``start``)
    does not, the tool acceleration is raised between the two to the largest value that
    still meets the factor (bisection), with the speed and joint scale interpolated in
    log acceleration; the level keeps the slower rung's index (retries step down from
    there). A load-tailored speed, not the ladder's fixed halvings, so a box that just
    misses a rung is not carried at half its safe acceleration.
    """
    if not 0 <= start < len(ladder):
        raise ConfigError(f"start level {start} out of range; allowed: 0..{len(ladder) - 1}")
    static = reached_factor(grip, orientations, 0.0)
    # the bottom rung is a reserve, not a rung to reach the factor on: otherwise a box
    # that just misses the factor at the rung above would crawl while a heavier one,
    # missing it at every rung, ran at the rung above
    regular = len(ladder) - 1 if len(ladder) > 1 else len(ladder)
    for idx in range(start, regular):
        lv = ladder[idx]
        if holds(grip, orientations, lv.a_tool, factor) < 0:
            continue
        if continuous and idx > start:
            lv = _between(grip, orientations, factor, ladder[idx - 1], lv)
        return LevelChoice(lv, reached_factor(grip, orientations, lv.a_tool), static)
    # no regular rung meets the factor: the slowest regular one where the grip still
    # reaches MIN_CARRY_FACTOR, else the reserve (~4 s more a carry)
    lv = ladder[-1]
    if (
        start < regular
        and holds(grip, orientations, ladder[regular - 1].a_tool, MIN_CARRY_FACTOR) >= 0
    ):
        lv = ladder[regular - 1]
    elif ladder is SPEED_LADDER and holds(grip, orientations, lv.a_tool, MIN_CARRY_FACTOR) < 0:
        lv = _creep(grip, orientations) or lv
    return LevelChoice(lv, reached_factor(grip, orientations, lv.a_tool), static)


def _creep(grip: Grip, orientations) -> SpeedLevel | None:
    """The fastest creep (``speed.creep``) at which the grip reaches ``MIN_CARRY_FACTOR``,
    or None where it misses it even at ``CREEP_A_TOOL``."""
    if holds(grip, orientations, CREEP_A_TOOL, MIN_CARRY_FACTOR) < 0:
        return None
    lo = _fastest_log_a(grip, orientations, MIN_CARRY_FACTOR, CREEP_A_TOOL, SPEED_LADDER[-1].a_tool)
    return creep(float(np.exp(lo)))


def _fastest_log_a(grip, orientations, factor: float, a_slow: float, a_fast: float) -> float:
    """The log of the largest tool acceleration between ``a_slow`` (where the grip meets
    ``factor``) and ``a_fast`` (where it does not) at which it meets it (a bisection in log
    acceleration, 10 halvings)."""
    lo, hi = np.log(a_slow), np.log(a_fast)
    for _ in range(10):
        mid = 0.5 * (lo + hi)
        lo, hi = (
            (mid, hi) if holds(grip, orientations, float(np.exp(mid)), factor) >= 0 else (lo, mid)
        )
    return lo


def _between(grip, orientations, factor, fast: SpeedLevel, slow: SpeedLevel) -> SpeedLevel:
    """The fastest level between two rungs (``slow`` passes, ``fast`` does not)."""
    lo = _fastest_log_a(grip, orientations, factor, slow.a_tool, fast.a_tool)
    f = (lo - np.log(slow.a_tool)) / (np.log(fast.a_tool) - np.log(slow.a_tool))
    return SpeedLevel(
        slow.index,
        float(np.exp(lo)),
        slow.v_tool + f * (fast.v_tool - slow.v_tool),
        slow.joint_scale + f * (fast.joint_scale - slow.joint_scale),
    )

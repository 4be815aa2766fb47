"""Geometry and timing of the executor's pick-and-place routine (:class:`ExecutorConfig`)."""

from __future__ import annotations

from dataclasses import dataclass

from step_sim.control.load import SAFETY_FACTOR


@dataclass(frozen=True)
class ExecutorConfig:
    """Geometry and timing of the pick-and-place routine."""

    standoff_m: float = 0.08
    """Pre-grasp distance from the face along its normal (m)."""
    press_m: float = 0.0
    """How far past the face plane the cup lips are driven (m). The vacuum pulls across
    the lips' last 4 mm (``gap`` in the gripper model), so the lips stop at the face: with
    the lip contact at its own stiffness (``solmix``), driving them 3 mm in pushed light
    boxes standing on a side face off along the belt (22 "no cup sealed" attempts in 40
    calibration trials, none at 0 mm)."""
    grasp_v_m_s: float | None = 0.25
    """Tool speed bound (m/s) of the last straight move onto the face, from the standoff
    (None: the unloaded level-0 bounds, as the approach). Palletizing cells come onto a
    case slowly (a reduced approach speed for the last centimetres): at level 0 the cups
    reached a free-standing 3 x 1 x 5 slab on the staging table fast enough to push it
    9 and 17 mm off (past the vacuum's 4 mm reach, no seal) and the third try toppled it
    off the table."""
    grasp_a_m_s2: float = 2.5
    """Tool acceleration bound (m/s^2) of that move."""
    lift_m: float = 0.10
    """Straight lift after the grasp (m)."""
    clearance_m: float = 0.05
    """Box bottom above walls / placed boxes while crossing (m)."""
    drop_m: float = 0.004
    """Box bottom above its target at release (m)."""
    slide_m: float = 0.012
    """How far off its target (m) a box to end against a wall or a taller neighbour goes
    down (``PlaceTarget.slide``): its side then passes 14 mm from the wall's edge, above
    the few mm of creep and tracking lag measured in the carry."""
    slide_height_m: float = 0.010
    """Height above the release height (m) from which such a box moves across onto its
    target."""
    vacuum_s: float = 0.15
    """Dwell for the vacuum to build before lifting (ejector cups evacuate in ~0.1-0.3 s)."""
    release_s: float = 0.1
    """Dwell after vacuum off before retreating (s)."""
    settle_max_s: float = 1.0
    """Longest wait for a released box to come to rest (s)."""
    retry_limit: int = 5
    """Failed attempts after which the action is reported failed (5: from level 0 the
    last try runs at the bottom of the six-rung ladder)."""
    recover_limit: int = 1
    """Re-picks of a box released tipped or off target that still lies in the bin near
    its target (``RECOVER_REACH_M``): picked again from where it settled, directly or
    through the staging table, and set down on the same target; each counts as a failed
    attempt (one speed level slower, within ``retry_limit``). 0: the release's outcome
    stands. In whole-bin episodes one tipped or dropped box claimed up to 490 grid
    cells (its bounding columns up to the grid top) and cost its episode up to 26 points
    of utilization."""
    reorient_radii: tuple[float, ...] = (1.0, 1.2, 0.85)
    """Distances from the base axis (m) at which side-face reorientations are tried."""
    via_step_m: float = 0.04
    """Spacing of via poses on straight tool moves (m)."""
    descent_step_m: float = 0.12
    """Via spacing of the long descent into the bin (sparser = a smoother spline)."""
    tipped_deg: float = 15.0
    """Settled tilt beyond which a box counts as tipped."""
    fallen_mm: float = 50.0
    """Settled displacement beyond which a box counts as fallen / misplaced."""
    neighbour_m: float = 0.8
    """Horizontal distance (m) within which other boxes count as neighbours of a pick:
    the lift clears their tops before the box moves sideways (conveyor slot pitch
    and the largest boxes' half diagonals)."""
    retreat_clear_m: float = 0.10
    """Cup lips above the bin wall top at the end of the retreat from the bin (m)."""
    retreat: bool = True
    """Retreat from the box once the action ends (placed or failed), so the next action
    starts clear of the bin. False: the arm stays where the action ended; a calibration
    trial, whose times end at the release and which is the episode's only action, does
    not spend simulation on an untimed move (the settled pose is then measured with the
    cups resting on the released face, vacuum off)."""
    load_speed: bool = True
    """Carry each grasp at the fastest level whose seal load (m (g + a) and the peel
    moment, on the cups that sealed) meets ``safety_factor`` (control/load.py); the
    level asked for is then a lower bound on the index."""
    safety_factor: float = SAFETY_FACTOR
    """Vacuum-gripper safety factor (Schmalz / Piab practice: 2)."""
    blend: bool = True
    """Run the loaded carry (lift, reorient, transport) as one blended time-optimal
    trajectory (control/blend.py) instead of rest-to-rest segments."""
    shift_grasps: bool = True
    """Also try grasps shifted off the face centre (control/cups.py: plate flush with a
    face edge, half or whole cup pitch) after the centred ones, in the order of the
    speed level the load check predicts for them, when no centred one plans (a plate
    larger than the face next to a wall or a neighbour, a low side face on the belt or
    the staging table). With speed from the load a grasp on fewer cups is carried slower,
    so it does not slip more often than a centred one
    (experiments/results/physics_episodes.md)."""

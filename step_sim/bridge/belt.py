"""The arm's wait for the belt after a pick: the boxes upstream move up a slot, the next
box of the stream is fed, and the arm plans its next pick only once they are at rest.

A fixed wait (:data:`BELT_WAIT_S`) covers the belt's run; a tall narrow box fed against
its stop may still rock then. Measured on the tuning seed's whole-bin store (seed 1,
STEP-3 episode 1): an 8 x 24 x 40 cm box fed into slot 2 stood 2.25 deg off upright when
the grid chose it, 0.3 deg 0.5 s later and upright after 1 s. The cell planned its top
grasp on the leaning box, where no one-row grip holds a 1.4 kg box on a labelled top:
all 9 weak-grip refusals of that store's STEP-3 and contact ReorientSpace-3 were such
boxes in slot 2. A cell with a camera waits for the pose to stop changing before it
plans; this one waits until every box on the belt is still (:func:`at_rest`), in steps
of :data:`REST_STEP_S`, at most :data:`MAX_REST_S` past the fixed wait. The wait is belt
time, as the fixed one is: no action is charged it, the record sums it
(``sim.belt_rest_s``).
"""

from __future__ import annotations

import numpy as np

BELT_WAIT_S = 1.5
"""Seconds the arm waits after a pick for the belt (runs 1 s after a feed) to settle."""
REST_SPIN_RAD_S = 0.02
"""Angular speed (rad/s) under which a box on the belt counts as still: a box rocking
1 deg about its base edge swings at about 0.1 rad/s."""
REST_SPEED_M_S = 0.005
"""Linear speed (m/s) under which a box counts as still (the belt carries a fed box onto
its stop at 0.25 m/s; ``release`` uses the same bound for a box set down)."""
REST_STEP_S = 0.1
"""Seconds between two looks at the belt while a box moves."""
MAX_REST_S = 3.0
"""Most seconds the arm waits past :data:`BELT_WAIT_S` for the belt's boxes to come to
rest; a box still moving then is planned for where it is (the grasp checks decide)."""


def at_rest(cell, boxes) -> bool:
    """Whether every box of ``boxes`` (indexes; None for an empty slot) is still."""
    return all(
        float(np.linalg.norm(cell.box_spin(b))) < REST_SPIN_RAD_S
        and float(np.linalg.norm(cell.box_velocity(b))) < REST_SPEED_M_S
        for b in boxes
        if b is not None
    )


def wait_for_belt(mover, cell, slots) -> float:
    """Hold the arm :data:`BELT_WAIT_S`, then until the boxes in ``slots`` (the task's
    slot -> box list) are at rest (:func:`at_rest`), at most :data:`MAX_REST_S` more;
    returns the seconds waited past the fixed wait."""
    mover.hold(BELT_WAIT_S)
    waited = 0.0
    while waited < MAX_REST_S - 1e-9 and not at_rest(cell, slots):
        mover.hold(REST_STEP_S)
        waited += REST_STEP_S
    return round(waited, 4)

"""The arm's wait for the belt (``bridge.belt``): the fixed wait, then until the boxes on
the belt are still, at most ``MAX_REST_S`` more."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.bridge.belt import (
    BELT_WAIT_S,
    MAX_REST_S,
    REST_SPIN_RAD_S,
    REST_STEP_S,
    at_rest,
    wait_for_belt,
)


class _Belt:
    """A mover and a cell in one: box 1 rocks, its spin decaying with held time."""

    def __init__(self, spin0: float, decay_s: float):
        self.t, self.spin0, self.decay_s = 0.0, spin0, decay_s

    def hold(self, seconds: float) -> None:
        self.t += seconds

    def box_spin(self, box: int) -> np.ndarray:
        spin = self.spin0 * np.exp(-self.t / self.decay_s) if box == 1 else 0.0
        return np.array([spin, 0.0, 0.0])

    def box_velocity(self, box: int) -> np.ndarray:
        return np.zeros(3)


def test_a_still_belt_takes_the_fixed_wait_only():
    belt = _Belt(0.0, 1.0)
    assert wait_for_belt(belt, belt, [0, None, 2]) == 0.0
    assert belt.t == pytest.approx(BELT_WAIT_S)


def test_a_rocking_box_is_waited_for_until_it_is_still():
    belt = _Belt(0.5, 0.5)
    waited = wait_for_belt(belt, belt, [0, 1, None])
    assert 0.0 < waited < MAX_REST_S
    assert at_rest(belt, [0, 1])
    # one step earlier it still rocked
    belt.t -= REST_STEP_S
    assert np.linalg.norm(belt.box_spin(1)) >= REST_SPIN_RAD_S


def test_the_wait_is_bounded():
    belt = _Belt(10.0, 100.0)
    assert wait_for_belt(belt, belt, [1]) == pytest.approx(MAX_REST_S)
    assert not at_rest(belt, [1])

"""The placement registry (packing/placements.py): every registered module builds by name, proposes only stable positions
inside the bin, names itself, and unknown names list the registered ones."""

import numpy as np
import pytest

from step_sim.errors import UnknownNameError
from step_sim.packing.bin import BinState
from step_sim.packing.placements import PLACEMENTS, make_placement
from step_sim.packing.support import is_stable


@pytest.mark.parametrize("name", sorted(PLACEMENTS))
def test_every_registered_module_packs_valid_positions(name):
    module = make_placement(name)
    assert module.name == name
    rng = np.random.default_rng(0)
    b = BinState((10, 10, 10))
    placed = 0
    for _ in range(40):
        size = tuple(int(v) for v in rng.integers(1, 6, 3))
        p = module.propose(b, size)
        if p is None:
            continue
        (sx, sy, sz), (x, y, z) = p.size, p.position
        assert sorted(p.size) == sorted(size)
        assert 0 <= x <= 10 - sx and 0 <= y <= 10 - sy and z + sz <= 10
        assert z == b.heightmap[x : x + sx, y : y + sy].max()
        assert is_stable(b.heightmap, p.size, p.position)
        b.place(p.size, p.position)
        placed += 1
    assert placed >= 10


def test_an_unknown_module_lists_the_registered_ones():
    with pytest.raises(UnknownNameError, match="allowed: .*cem.*contact"):
        make_placement("cme")


def test_the_linear_names_are_the_shipped_weights_and_objects_stand_for_themselves():
    from step_sim.errors import ConfigError
    from step_sim.packing.placement import HeuristicPlacement
    from step_sim.packing.placement_linear import SHIPPED_WEIGHTS
    from step_sim.packing.placements import LINEAR

    assert set(LINEAR) == set(SHIPPED_WEIGHTS)
    module = HeuristicPlacement()
    assert make_placement(module) is module
    with pytest.raises(ConfigError, match="neither a registered name"):
        make_placement(object())

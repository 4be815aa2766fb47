"""The cost table's optional ``height`` block (costs_height.py): an action priced by the
height of the cell its placement lands in."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim.errors import RecordError
from step_sim.packing import FACES, PackingEnv, TableCost, make_item
from step_sim.packing.costs_height import HeightTerm, height_term


def _table(height=None) -> dict:
    faces = {f: {str(c): {"mean": 5.0 + i + c} for c in range(3)} for i, f in enumerate(FACES)}
    t = {"schema": "step-sim.costs/1", "units": "s", "scale": 20.0, "faces": faces}
    if height is not None:
        t["height"] = height
    return t


def test_the_height_addend_follows_the_target_cells_height():
    plain = TableCost(_table())
    high = TableCost(_table({"offset": 2.0, "per_cell": -0.5}))
    assert high.position_dependent and not plain.position_dependent
    item = make_item(0, (2, 3, 4), dict(zip(FACES, [0, 1, 2, 0, 1], strict=True)))
    for face in FACES:
        base = plain.time_cost(item, face)
        assert high.time_cost(item, face) == base  # no position: no addend
        for z in (0, 3, 9):
            got = high.time_cost(item, face, position=(1, 2, z))
            assert got == pytest.approx(base + 2.0 - 0.5 * z)
    assert high.describe()["height"] == {"offset": 2.0, "per_cell": -0.5}


def test_a_negative_total_is_clipped_to_zero():
    cost = TableCost(_table({"offset": -50.0, "per_cell": 0.0}))
    assert cost.time_cost(make_item(0, (2, 2, 2)), "top", position=(0, 0, 0)) == 0.0


@pytest.mark.parametrize(
    "block, message",
    [
        ({"offset": 1.0}, "needs 'offset' and 'per_cell'"),
        ([1.0, 2.0], "needs 'offset' and 'per_cell'"),
        ({"offset": "1", "per_cell": 0.1}, "height.offset '1' must be a finite number"),
        ({"offset": 1.0, "per_cell": float("nan")}, "height.per_cell nan"),
    ],
)
def test_a_malformed_height_block_is_a_one_line_error(block, message):
    with pytest.raises(RecordError, match=message) as err:
        TableCost(_table(block))
    assert "\n" not in str(err.value)


def test_no_block_no_term_and_zero_without_a_position():
    assert height_term(_table()) is None
    assert HeightTerm(1.0, -0.2).add(None) == 0.0


def test_the_env_prices_each_action_at_its_proposed_height():
    cost = TableCost(_table({"offset": 0.0, "per_cell": 1.0}))
    plain = TableCost(_table())
    env, ref = (
        PackingEnv(buffer_size=3, cost_model=cost),
        PackingEnv(buffer_size=3, cost_model=plain),
    )
    obs, _ = env.reset(seed=4)
    ref_obs, _ = ref.reset(seed=4)
    rng = np.random.default_rng(0)
    heights = set()
    for _ in range(25):
        mask = obs["action_mask"]
        if not mask.any():
            break
        for a in np.flatnonzero(mask):
            z = int(env._rows[a][5])  # the proposal's cell height
            heights.add(z)
            assert env.time_cost(int(a)) == pytest.approx(ref.time_cost(int(a)) + z)
        a = int(rng.choice(np.flatnonzero(mask)))
        obs, _, term, trunc, _ = env.step(a)
        ref_obs, *_ = ref.step(a)
        if term or trunc:
            break
    assert len(heights) > 2  # the episode reached several heights

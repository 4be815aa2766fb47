"""The one carton mass (step_sim/cartons.py): what the cell builds, what the grid prices,
and the mass classes as the tertiles of the item stream."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from step_sim.cartons import (
    CARTON_DENSITY,
    MASS_CLASSES,
    MASS_EDGES_KG,
    carton_mass,
    class_shares,
    draw_dims_in_class,
    mass_class,
    stream_masses,
)
from step_sim.errors import ConfigError


def test_carton_mass_is_the_cells_box_mass():
    from step_sim.sim.boxes import BoxSpec

    assert carton_mass((1, 2, 5)) == pytest.approx(0.076 * 0.156 * 0.396 * CARTON_DENSITY)
    for dims in [(1, 1, 1), (2, 3, 4), (5, 5, 5)]:
        assert BoxSpec(0, dims).mass == carton_mass(dims)
        assert BoxSpec(0, dims, cell_m=0.1).mass == carton_mass(dims, 0.1)


def test_mass_class_counts_the_edges_reached():
    lo, hi = MASS_EDGES_KG
    assert [mass_class(m) for m in (0.0, lo - 1e-9, lo, hi - 1e-9, hi, 50.0)] == [
        "light", "light", "medium", "medium", "heavy", "heavy",
    ]  # fmt: skip
    with pytest.raises(ConfigError, match="one more"):
        mass_class(1.0, (1.0, 2.0), ("a", "b"))


def test_edges_are_the_tertiles_of_the_stream_and_a_most_balanced_split():
    masses = stream_masses()
    assert len(masses) == 125
    q1, q2 = np.quantile(masses, [1 / 3, 2 / 3])
    tertiles = [
        np.mean(masses <= q1),
        np.mean((masses > q1) & (masses <= q2)),
        np.mean(masses > q2),
    ]
    assert class_shares(masses, MASS_EDGES_KG) == pytest.approx(tertiles)
    assert [round(s * 125) for s in class_shares(masses, MASS_EDGES_KG)] == [44, 43, 38]
    # each edge lies strictly between its quantile and the next heavier stream mass
    for edge, q in zip(MASS_EDGES_KG, (q1, q2), strict=True):
        assert q < edge < masses[masses > q].min()

    # no split between adjacent distinct masses is closer to thirds (squared distance)
    def score(edges):
        return sum((s - 1 / 3) ** 2 for s in class_shares(masses, edges))

    distinct = np.unique(masses.round(9))
    cuts = (distinct[:-1] + distinct[1:]) / 2
    best = min(score(e) for e in itertools.combinations(cuts, 2))
    assert score(MASS_EDGES_KG) == pytest.approx(best)


def test_boxes_drawn_in_a_class_cover_that_class_of_the_stream():
    rng = np.random.default_rng(3)
    for name in MASS_CLASSES:
        want = {
            d for d in itertools.product(range(1, 6), repeat=3)
            if mass_class(carton_mass(d)) == name
        }  # fmt: skip
        got = [draw_dims_in_class(rng, name) for _ in range(1500)]
        assert set(got) == want  # every triple of the class, nothing outside it
    small = {draw_dims_in_class(rng, "light", 2, 3) for _ in range(200)}
    assert small and all(2 <= d <= 3 for dims in small for d in dims)
    with pytest.raises(ConfigError, match="mass class 'huge'"):
        draw_dims_in_class(rng, "huge")
    with pytest.raises(ConfigError, match="no box of 1..1 cells is heavy"):
        draw_dims_in_class(rng, "heavy", 1, 1)


def test_one_face_list_for_the_grid_the_cell_and_the_tables():
    from step_sim.calibrate.plan import FACES as plan_faces
    from step_sim.cartons import FACES
    from step_sim.control.cost_table import FACES as table_faces
    from step_sim.packing.faces import FACES as grid_faces
    from step_sim.rl.train_config import TrainConfig
    from step_sim.sim.boxes import FACES as cell_faces

    assert FACES == ("top", "front", "back", "left", "right")
    assert all(f is FACES for f in (plan_faces, table_faces, grid_faces, cell_faces))
    assert TrainConfig().faces is FACES

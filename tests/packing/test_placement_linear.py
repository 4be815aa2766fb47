"""The linear (CEM-tuned) placement: features, the scan, the weights file, the env."""

import json

import numpy as np
import pytest
from scipy import ndimage

from step_sim.episodes import play_grid
from step_sim.errors import RecordError
from step_sim.packing import PackingEnv
from step_sim.packing._linear_kernel import (
    FEATURES,
    N_FEATURES,
    OBJECTIVE_FACES,
    candidate_features,
    linear_scan,
    packed_volume,
    window_maxima,
)
from step_sim.packing.bin import BinState
from step_sim.packing.placement_cem import START, CemConfig, streams
from step_sim.packing.placement_linear import (
    DEFAULT_WEIGHTS,
    LinearPlacement,
    PlacementWeights,
    load_weights,
)
from step_sim.packing.placements import make_placement
from step_sim.packing.support import is_stable
from step_sim.policies import make_policy
from step_sim.seeds import episode_seeds

from .helpers import Voxels


def _random_bin(seed: int, items: int = 12) -> BinState:
    rng = np.random.default_rng(seed)
    b = BinState((10, 10, 10))
    for _ in range(items):
        p = make_placement("heuristic").propose(b, tuple(int(v) for v in rng.integers(1, 6, 3)))
        if p is not None:
            b.place(p.size, p.position)
    return b


def _features(h, x, y, z, size):
    f = np.zeros(N_FEATURES)
    tables = window_maxima(h)
    candidate_features(h, h.min(), tables, x, y, z, *size, 10, f, np.empty_like(h),
                       np.zeros(h.shape, bool), np.empty(h.size, np.int64),
                       np.empty((5, 5), np.int64))  # fmt: skip
    return dict(zip(FEATURES, f, strict=True))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_features_match_an_independent_computation(seed):
    h = np.asarray(_random_bin(seed).heightmap, dtype=np.int64)
    (x, y), (sx, sy, sz) = (2, 3), (3, 2, 2)
    z = int(h[x : x + sx, y : y + sy].max())
    g = h.copy()
    g[x : x + sx, y : y + sy] = z + sz
    f = _features(h, x, y, z, (sx, sy, sz))
    assert f["hollow"] == (z - h[x : x + sx, y : y + sy]).sum()
    assert (f["bottom"], f["top"], f["x"], f["y"]) == (z, z + sz, x, y)
    assert f["bumpiness"] == np.abs(np.diff(g, axis=0)).sum() + np.abs(np.diff(g, axis=1)).sum()
    assert f["max_height"] == g.max() and f["height_squares"] == pytest.approx((g**2).sum() / 10)
    assert f["above_lowest"] == z - h.min() and f["footprint"] == sx * sy
    plateaus = sum(ndimage.label(g == v)[1] for v in np.unique(g))
    assert f["plateaus"] == plateaus
    for k, name in ((5, "room_5"), (4, "room_4"), (3, "room_3")):
        windows = [g[a : a + k, b : b + k].max() for a in range(11 - k) for b in range(11 - k)]
        assert f[name] == min(windows)

    def lowest(a, b):  # lowest a x b window maximum of the afterstate
        return min(g[i : i + a, j : j + b].max() for i in range(11 - a) for j in range(11 - b))

    fits = sum(
        1
        for u in range(1, 6)
        for v in range(1, 6)
        for t in range(1, 6)
        if min(lowest(u, v), lowest(v, u)) + t <= 10
    )
    assert f["fits"] == fits


def test_the_scan_picks_the_lowest_score_among_stable_positions():
    b = _random_bin(4)
    h = np.asarray(b.heightmap, dtype=np.int64)
    w = START + np.random.default_rng(0).normal(0, 0.3, N_FEATURES)
    size = (2, 3, 2)
    best = None
    for x in range(11 - size[0]):
        for y in range(11 - size[1]):
            z = int(h[x : x + size[0], y : y + size[1]].max())
            if z + size[2] <= 10 and is_stable(h, size, (x, y, z)):
                s = float(np.dot(w, list(_features(h, x, y, z, size).values())))
                if best is None or s < best[0] - 1e-9:
                    best = (s, x, y, z)
    score, bx, by, bz = linear_scan(h, 10, *(np.array([v]) for v in size), w)
    assert (bx[0], by[0], bz[0]) == best[1:] and score[0] == pytest.approx(best[0])


def test_compiled_and_plain_python_scans_agree():
    if not hasattr(linear_scan, "py_func"):
        pytest.skip("numba not installed: only the plain path exists")
    h = np.asarray(_random_bin(5).heightmap, dtype=np.int64)
    w = START + np.random.default_rng(1).normal(0, 0.3, N_FEATURES)
    fx, fy, fz = np.array([1, 4, 5, 3]), np.array([2, 4, 1, 3]), np.array([3, 1, 2, 5])
    a = linear_scan(h, 10, fx, fy, fz, w)
    b = linear_scan.py_func(h, 10, fx, fy, fz, w)
    for u, v in zip(a, b, strict=True):
        np.testing.assert_allclose(u, v)


@pytest.mark.parametrize("objective", sorted(OBJECTIVE_FACES))
def test_the_env_plays_what_the_tuner_scores(objective):
    """The CEM optimizes the fast episode loop; the env with the module and the rule the
    objective names must agree, episode by episode."""
    w = START + np.random.default_rng(3).normal(0, 0.3, N_FEATURES)
    policy = make_policy(objective, buffer_size=1)
    env = PackingEnv(buffer_size=1, faces=tuple(policy.faces),
                     placement=LinearPlacement(PlacementWeights(tuple(w))))  # fmt: skip
    seeds = episode_seeds(0, 3)
    played = [play_grid(env, policy, np.array([0.5, 0.5]), s) for s in seeds]
    dims, costs = streams(CemConfig(objective=objective), [s.env for s in seeds])
    n_faces = OBJECTIVE_FACES[objective]
    fast = [packed_volume(d, c, 10, w, np.array([10, 10]), n_faces) / 1000
            for d, c in zip(dims, costs, strict=True)]  # fmt: skip
    assert [r["utilization"] for r in played] == pytest.approx(fast)
    vox = Voxels((10, 10, 10))
    for p in env.placements:  # the last episode's placements are physically valid
        vox.add(p.size, p.position)


def test_shipped_weights_load_and_reorient_space_uses_them_across_faces():
    shipped = load_weights(DEFAULT_WEIGHTS)
    assert shipped.provenance["validation_util"] > 0
    policy = make_policy("reorient-space", buffer_size=1)
    env = PackingEnv(buffer_size=1, faces=tuple(policy.faces), placement="cem")
    (seeds,) = episode_seeds(7, 1)
    rec = play_grid(env, policy, np.array([0.5, 0.5]), seeds)
    assert rec["utilization"] > 0.4


def test_weights_round_trip_and_bad_files_name_the_problem(tmp_path):
    w = PlacementWeights(tuple(range(N_FEATURES)), {"note": "test"})
    path = w.save(tmp_path / "w.json")
    assert load_weights(path) == w
    data = json.loads(path.read_text())
    cases = [
        ({**data, "schema": "other/1"}, "schema must be"),
        ({**data, "weights": {k: 1 for k in FEATURES[1:]}}, "must name exactly the features"),
        ({**data, "weights": {**data["weights"], "hollow": "1"}}, "hollow is '1', not a number"),
        ({**data, "provenance": []}, "'provenance' must be an object"),
    ]
    for bad, message in cases:
        (tmp_path / "bad.json").write_text(json.dumps(bad))
        with pytest.raises(RecordError, match=message):
            load_weights(tmp_path / "bad.json")
    with pytest.raises(RecordError, match="non-finite weight for hollow"):
        PlacementWeights((float("nan"),) + (0.0,) * (N_FEATURES - 1))
    with pytest.raises(RecordError, match=f"3 values for {N_FEATURES} features"):
        PlacementWeights((0.0, 1.0, 2.0))


def test_a_file_written_before_a_later_feature_loads_it_at_zero(tmp_path):
    shipped = load_weights(DEFAULT_WEIGHTS).to_json()
    old = {**shipped, "weights": {k: v for k, v in shipped["weights"].items() if k != "fits"}}
    (tmp_path / "old.json").write_text(json.dumps(old))
    loaded = load_weights(tmp_path / "old.json")
    assert loaded.array()[FEATURES.index("fits")] == 0.0
    assert loaded.provenance["added_features"]["fits"].startswith("added at weight 0")
    del old["weights"]["room_3"]  # an older feature missing is still an error
    (tmp_path / "old.json").write_text(json.dumps(old))
    with pytest.raises(RecordError, match="must name exactly the features"):
        load_weights(tmp_path / "old.json")

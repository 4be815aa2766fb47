"""The optional face_features observation: hollow cells, side contact and key margin per
proposal."""

import numpy as np

from step_sim.packing import PackingEnv
from step_sim.packing.candidate_features import candidate_features


def _brute(h: np.ndarray, row) -> tuple[int, int]:
    """Both features by walking cells one at a time."""
    sx, sy, sz, x, y, z = (int(v) for v in row[:6])
    L, W = h.shape
    hollow = sum(z - int(h[i, j]) for i in range(x, x + sx) for j in range(y, y + sy))
    touch = 0
    for dz in range(z, z + sz):  # every cell face on the four sides at height dz
        for j in range(y, y + sy):
            touch += x == 0 or h[x - 1, j] > dz
            touch += x + sx == L or h[x + sx, j] > dz
        for i in range(x, x + sx):
            touch += y == 0 or h[i, y - 1] > dz
            touch += y + sy == W or h[i, y + sy] > dz
    return hollow, touch


def test_features_match_a_cell_by_cell_count():
    env = PackingEnv(buffer_size=4, n_ems=30, face_features=True)
    rng = np.random.default_rng(0)
    checked = 0
    for seed in range(3):
        obs, _ = env.reset(seed=seed)
        for _ in range(25):
            feats, mask = obs["face_features"], obs["action_mask"]
            assert env.observation_space["face_features"].contains(feats)
            assert not feats[mask == 0].any()
            assert not feats[:, 2].any()  # the heuristic module's key is no score: margin 0
            for a in np.flatnonzero(mask):
                assert tuple(feats[a, :2]) == _brute(env.bin.heightmap, obs["item_faces"][a])
                checked += 1
            obs, _, term, trunc, _ = env.step(int(rng.choice(np.flatnonzero(mask))))
            if term or trunc:
                break
    assert checked > 200


def test_features_are_opt_in_and_do_not_change_the_episode():
    plain = PackingEnv(buffer_size=3, n_ems=30)
    rich = PackingEnv(buffer_size=3, n_ems=30, face_features=True)
    o1, _ = plain.reset(seed=4)
    o2, _ = rich.reset(seed=4)
    assert "face_features" not in o1 and "face_features" not in plain.observation_space.spaces
    for _ in range(10):
        a = int(np.flatnonzero(o1["action_mask"])[-1])
        for key in o1:
            np.testing.assert_array_equal(o1[key], o2[key])
        np.testing.assert_array_equal(
            o2["face_features"][:, :2],
            candidate_features(rich.bin.heightmap, o2["item_faces"], o2["action_mask"]),
        )
        o1, *_ = plain.step(a)
        o2, *_ = rich.step(a)


def test_the_key_margin_is_each_face_against_its_items_best_on_a_linear_placement():
    from step_sim.packing._linear_kernel import KEY_SCALE

    env = PackingEnv(buffer_size=3, n_ems=30, face_features=True, placement="cem-fits")
    obs, _ = env.reset(seed=2)
    rng = np.random.default_rng(1)
    for _ in range(8):
        feats, mask, keys = obs["face_features"], obs["action_mask"], env.proposal_keys
        for slot in range(3):
            valid = np.flatnonzero(mask[5 * slot : 5 * slot + 5]) + 5 * slot
            if valid.size:
                want = (keys[valid] - keys[valid].min()) / KEY_SCALE
                np.testing.assert_allclose(feats[valid, 2], want, rtol=1e-6)
                assert feats[valid, 2].min() == 0
        assert not feats[mask == 0].any()
        obs, *_ = env.step(int(rng.choice(np.flatnonzero(mask))))

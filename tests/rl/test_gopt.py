"""Learned (GOPT-like) placement: candidates, masks, feasibility, env plug-in, checkpoints."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from step_sim.errors import CheckpointError, ConfigError
from step_sim.packing import BinState, PackingEnv
from step_sim.packing.items import ItemSampler
from step_sim.packing.placement import NO_PROPOSAL, HeuristicPlacement
from step_sim.packing.placements import make_placement
from step_sim.rl.gopt import GoptConfig, GoptNet
from step_sim.rl.gopt_env import EMS_FEATURES, N_SLOTS, PlacementTrainEnv, candidates
from step_sim.rl.learned_placement import (
    LearnedPlacement,
    batch,
    load_gopt,
    make_env_with_learned_placement,
    save_gopt,
)

SMALL = GoptConfig(d=16, blocks=1, heads=2, n_ems=40)


@pytest.fixture(scope="module")
def ckpt(tmp_path_factory):
    """An untrained (random-weight) checkpoint: the tests check mechanics, not skill."""
    torch.manual_seed(0)
    return save_gopt(tmp_path_factory.mktemp("gopt") / "g.pt", GoptNet(SMALL))


def _filled_bin(seed: int, n: int) -> BinState:
    b = BinState((10, 10, 10))
    s = ItemSampler(1, 5, rng=np.random.default_rng(seed), bin_size=b.size)
    h = HeuristicPlacement()
    for _ in range(n):
        p = h.propose(b, s.next().dims)
        if p is not None:
            b.place(p.size, p.position)
    return b


@pytest.mark.parametrize("seed", range(4))
def test_candidates_feasibility_matches_can_place(seed):
    b = _filled_bin(seed, 8 + 3 * seed)
    c = candidates(b, (3, 2, 2), n_ems=40)
    n = int(c.ems_mask.sum())
    assert c.ems.shape == (40, EMS_FEATURES) and c.feasible.shape == (40, N_SLOTS)
    assert n == min(40, len(b.ems(1000))) and not c.feasible[n:].any()
    for e in range(n):
        for k in range(N_SLOTS):
            size = tuple(c.sizes[k % 2])
            pos = tuple(int(v) for v in c.positions[e, k])
            inside = min(pos) >= 0
            assert c.feasible[e, k] == (inside and b.can_place(size, pos)), (e, k, pos)


def test_masked_candidates_are_never_chosen():
    torch.manual_seed(1)
    net = GoptNet(SMALL).eval()
    cands = [candidates(_filled_bin(s, 12), (2, 3, 1), 40) for s in range(6)]
    with torch.no_grad():
        logits, value = net(*batch(cands))
    assert logits.shape == (6, 40 * N_SLOTS) and value.shape == (6,)
    feas = torch.from_numpy(np.stack([c.feasible for c in cands])).flatten(1)
    probs = torch.softmax(logits, dim=1)
    assert float(probs[~feas].max()) == 0.0
    for _ in range(20):
        a = torch.multinomial(probs, 1).squeeze(1)
        assert bool(feas[torch.arange(6), a].all())


def test_learned_proposals_are_feasible(ckpt):
    mod = LearnedPlacement(ckpt, fallback=False)
    rng = np.random.default_rng(3)
    for seed in range(3):
        b = _filled_bin(seed, 10)
        sizes = [tuple(int(v) for v in rng.integers(1, 6, 3)) for _ in range(6)]
        rows, keys = mod.propose_array(b, sizes)
        for r, k in zip(rows, keys, strict=True):
            if k != NO_PROPOSAL:
                assert b.can_place(r[:3], r[3:6])
            else:
                assert r[3] == -1


def test_env_with_object_placement_is_deterministic(ckpt):
    def run():
        env = make_env_with_learned_placement(ckpt, buffer_size=2)
        obs, _ = env.reset(seed=5)
        done = False
        while not done:  # first valid action: the placements come from the learned module
            obs, _, term, trunc, _ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))
            done = term or trunc
        return env.record("first", [1.0, 0.0])

    a, b = run(), run()
    assert a["env"]["placement"] == "learned" and a["placements"] == b["placements"]
    assert len(a["placements"]) > 5


def test_make_placement_rejects_non_modules():
    with pytest.raises(ConfigError, match="propose"):
        make_placement(object())
    mod = HeuristicPlacement()
    assert make_placement(mod) is mod
    env = PackingEnv(placement=mod)
    env.reset(seed=0)
    assert env.record("x", [1, 0])["env"]["placement"] == "heuristic"


def test_checkpoint_round_trip_and_corrupt(ckpt, tmp_path):
    net, data = load_gopt(ckpt)
    assert data["config"] == SMALL.to_dict()
    c = candidates(_filled_bin(0, 5), (2, 2, 2), 40)
    torch.manual_seed(0)
    ref = GoptNet(SMALL).eval()
    with torch.inference_mode():
        assert torch.equal(net(*batch([c]))[0], ref(*batch([c]))[0])
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a checkpoint")
    with pytest.raises(CheckpointError, match="corrupt"):
        LearnedPlacement(bad)
    with pytest.raises(CheckpointError, match="does not exist"):
        load_gopt(tmp_path / "missing.pt")


def test_train_env_episode_ends_when_nothing_fits():
    env = PlacementTrainEnv(n_ems=40)
    c, total, steps = env.reset(np.random.default_rng(0)), 0.0, 0
    while c is not None:
        r, c = env.step(int(np.flatnonzero(c.feasible.ravel())[0]))
        total, steps = total + r, steps + 1
    assert steps > 5 and total == pytest.approx(env.bin.utilization)


def test_gopt_var1_joint_choice_is_feasible_and_deterministic(tmp_path):
    from step_sim.packing.records import validate_record
    from step_sim.rl.gopt_var1 import GoptVar1Policy, make_var1_env

    torch.manual_seed(2)
    path = save_gopt(
        tmp_path / "v1.pt", GoptNet(GoptConfig(d=16, blocks=1, heads=2, n_ems=40, faces=3))
    )
    with pytest.raises(CheckpointError, match="faces"):
        LearnedPlacement(path)  # a joint 3-face network is not a placement module

    def run():
        pol = GoptVar1Policy(path)
        env = make_var1_env(pol)
        obs, _ = env.reset(seed=3)
        done = False
        while not done:
            a = pol.act(env, obs, np.array([1.0, 0.0]))
            key = env.proposal_keys[a]
            assert key == env.proposal_keys[obs["action_mask"] != 0].min()  # joint argmax
            obs, _, term, trunc, _ = env.step(a)
            done = term or trunc
        return env.record(pol.name, [1.0, 0.0])

    a, b = run(), run()
    validate_record(a)  # every placement re-checked against the support rule
    assert a["placements"] == b["placements"] and len(a["placements"]) > 5
    assert {p["face"] for p in a["placements"]} <= {"top", "front", "left"}
    pol = GoptVar1Policy(path)
    with pytest.raises(ConfigError, match="placement=policy.placement"):
        pol.bind(PackingEnv(buffer_size=1))


def test_contact_key_changes_scores_not_positions(ckpt):
    from step_sim.errors import UnknownNameError
    from step_sim.packing.placement import contact_score

    b = _filled_bin(1, 9)
    sizes = [(2, 3, 1), (4, 1, 2), (3, 3, 3)]
    rows_p, keys_p = LearnedPlacement(ckpt).propose_array(b, sizes)
    mod = LearnedPlacement(ckpt, key="contact")
    rows_c, keys_c = mod.propose_array(b, sizes)
    assert mod.name == "learned-contactkey" and np.array_equal(rows_p, rows_c)
    for r, k in zip(rows_c, keys_c, strict=True):
        assert k == contact_score(b.heightmap, 10, r[:3], r[3:6])
    with pytest.raises(UnknownNameError, match="position"):
        LearnedPlacement(ckpt, key="volume")

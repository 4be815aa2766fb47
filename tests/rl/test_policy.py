import numpy as np
import pytest
import torch

from step_sim.errors import CheckpointError
from step_sim.rl.checkpoint import save_checkpoint
from step_sim.rl.configs import get_config
from step_sim.rl.networks import StepNet
from step_sim.rl.train_config import config_to_dict

pytest.importorskip("step_sim.packing.env")

from .helpers import play_valid_episode  # noqa: E402


@pytest.fixture
def ckpt(tmp_path):
    cfg = get_config("tiny")
    torch.manual_seed(0)
    return save_checkpoint(
        tmp_path / "p.pt", {"config": config_to_dict(cfg), "model": StepNet(cfg.model).state_dict()}
    )


@pytest.mark.parametrize("k", [1, 3, 5])
def test_registry_policy_plays_valid_episodes(ckpt, k):
    from step_sim.packing.env import PackingEnv
    from step_sim.policies import make_policy

    pol = make_policy("step", checkpoint=ckpt, buffer_size=k, simulations=3)
    pol.reset(np.random.default_rng(0))
    env = PackingEnv(buffer_size=k, n_ems=20)
    assert play_valid_episode(env, pol, seed=k)["utilization"] > 0


def test_sampling_mode_respects_mask(ckpt):
    from step_sim.packing.env import PackingEnv
    from step_sim.rl.policy import StepPolicy

    pol = StepPolicy(checkpoint=ckpt, greedy=False)
    pol.reset(np.random.default_rng(1))
    env = PackingEnv(buffer_size=5, n_ems=20)
    obs, _ = env.reset(seed=0)
    for _ in range(50):
        assert obs["action_mask"][pol.act(env, obs, np.array([0.5, 0.5]))] == 1


def test_missing_checkpoint():
    from step_sim.rl.policy import StepPolicy

    with pytest.raises(CheckpointError):
        StepPolicy(checkpoint="/nonexistent/x.pt")


def test_teacher_prefers_cheap_faces_when_time_only():
    from step_sim.packing.env import PackingEnv
    from step_sim.rl.teacher import teacher_scores

    env = PackingEnv(buffer_size=5, n_ems=30)
    obs, _ = env.reset(seed=3)
    scores = teacher_scores(env, obs, np.array([0.0, 1.0]))
    assert np.isinf(scores[obs["action_mask"] == 0]).all()
    a = int(np.argmax(scores))
    feasible = obs["time_costs"][obs["action_mask"] == 1, 0]
    assert obs["time_costs"][a, 0] <= np.sort(feasible)[1]  # cheapest or tied/next by lookahead
    obs2, *_ = env.step(a)  # the snapshot/restore loop left the env unchanged


def test_the_spec_uses_the_trained_placement(tmp_path):
    from dataclasses import replace

    from step_sim.episodes import EpisodeSpec

    cfg = get_config("tiny")
    cfg.placement = "contact"
    path = save_checkpoint(
        tmp_path / "c.pt", {"config": config_to_dict(cfg), "model": StepNet(cfg.model).state_dict()}
    )
    spec = EpisodeSpec(policy="step", buffer_size=3, checkpoint=str(path))
    episode = spec.build()
    assert episode.policy.trained_placement == "contact"
    assert episode.env.placement.name == "contact"
    # an explicit placement wins
    assert replace(spec, placement="heuristic").build().env.placement.name == "heuristic"


@pytest.mark.parametrize("placement", ["heuristic", "contact"])
def test_registered_teacher_plays_valid_episodes(placement):
    from step_sim.packing.env import PackingEnv
    from step_sim.policies import make_policy
    from step_sim.rl.teacher import WASTE_WEIGHT, default_waste_weight

    pol = make_policy("teacher", buffer_size=2)
    env = PackingEnv(buffer_size=2, n_ems=20, placement=placement)
    play_valid_episode(env, pol, seed=3, w=(0.9, 0.1))
    assert default_waste_weight(placement) == (1.0 if placement == "contact" else WASTE_WEIGHT)


def test_registered_teacher_with_key_unit_picks_the_best_key_score():
    from step_sim.packing.env import PackingEnv
    from step_sim.policies import make_policy
    from step_sim.rl.teacher import KEY_UNIT, teacher_scores

    pol = make_policy("teacher", buffer_size=3, horizon=0, key_unit=KEY_UNIT)
    env = PackingEnv(buffer_size=3, n_ems=20, placement="cem-fits")
    obs, _ = env.reset(seed=5)
    w = np.array([0.95, 0.05])
    for _ in range(8):
        a = pol.act(env, obs, w)
        scores = teacher_scores(env, obs, w, 0, key_unit=KEY_UNIT)
        assert scores[a] == scores.max()
        obs, *_ = env.step(a)
    play_valid_episode(env, pol, seed=6, w=(0.5, 0.5))


def test_face_feature_policy_computes_missing_features_from_the_env(tmp_path):
    from step_sim.packing.env import PackingEnv
    from step_sim.rl.policy import StepPolicy

    cfg = get_config("tiny")
    cfg.model.face_features = 2
    torch.manual_seed(0)
    path = save_checkpoint(
        tmp_path / "f.pt", {"config": config_to_dict(cfg), "model": StepNet(cfg.model).state_dict()}
    )
    pol = StepPolicy(checkpoint=path)
    plain = PackingEnv(buffer_size=3, n_ems=10)
    rich = PackingEnv(buffer_size=3, n_ems=10, face_features=True)
    o1, _ = plain.reset(seed=2)
    o2, _ = rich.reset(seed=2)
    w = np.array([0.9, 0.1])
    for _ in range(10):
        a = pol.act(plain, o1, w)
        assert a == pol.act(rich, o2, w)
        o1, _, t1, *_ = plain.step(a)
        o2, *_ = rich.step(a)
        if t1:
            break

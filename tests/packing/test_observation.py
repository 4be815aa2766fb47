"""The env's observation (packing/observation.py): padded to its space, masks as int8."""

import numpy as np

from step_sim.packing import EnvConfig, PackingEnv
from step_sim.packing.observation import observation, observation_space


def test_an_observation_lies_in_its_space_and_pads_the_ems():
    cfg = EnvConfig(buffer_size=2, n_ems=4)
    n = 10
    space = observation_space(cfg, n)
    ems = np.array([[0, 0, 0, 10, 10, 10], [0, 0, 2, 5, 5, 10]], np.float32)
    rows = np.zeros((n, 7), np.float32)
    mask = np.zeros(n, bool)
    mask[3] = True
    obs = observation(cfg, ems, rows, np.arange(n, dtype=float), mask, np.ones(n, np.int8))
    assert space.contains(obs)
    assert obs["ems_mask"].tolist() == [1, 1, 0, 0]
    assert not obs["ems"][2:].any()
    assert obs["action_mask"].dtype == np.int8 and obs["action_mask"][3] == 1
    assert obs["time_costs"].shape == (n, 1)


def test_the_envs_observations_are_its_space_and_copies():
    env = PackingEnv(buffer_size=3, face_features=True)
    obs, _ = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    obs["item_faces"][:] = -1  # the caller's copy, not the env's rows
    assert env.observation_space.contains(env.step(int(np.flatnonzero(obs["action_mask"])[0]))[0])

"""The task registry's environments: one compile per cell built."""

from __future__ import annotations

import numpy as np
from dm_control import composer

from step_sim import sim

from .conftest import plain


def test_no_entity_of_a_cell_edits_its_mjcf_per_episode():
    # what lets registry.load skip dm_control's second compile at the first reset
    env = sim.load("pack_buffer3", specs=[plain(i, (2, 2, 2)) for i in range(3)])
    assert type(env.task).initialize_episode_mjcf is composer.Task.initialize_episode_mjcf
    entities = list(env.task.root_entity.iter_entities())
    assert len(entities) > 3
    for e in entities:
        assert type(e).initialize_episode_mjcf is composer.Entity.initialize_episode_mjcf, e


def test_the_first_reset_keeps_the_constructors_physics_and_resets_its_state():
    env = sim.load("pack_buffer1", specs=[plain(0, (3, 3, 3))])
    physics = env.physics
    physics.data.qpos[:] += 0.01  # a state the reset must undo
    env.reset()
    assert env.physics is physics
    fresh = sim.load("pack_buffer1", specs=[plain(0, (3, 3, 3))])
    fresh.reset()
    np.testing.assert_array_equal(env.physics.data.qpos, fresh.physics.data.qpos)
    np.testing.assert_array_equal(env.physics.model.geom_size, fresh.physics.model.geom_size)

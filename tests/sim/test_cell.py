"""Registered scenes compile cleanly, boxes rest still, sleeping stacks wake on contact."""

from __future__ import annotations

import numpy as np
import pytest

from step_sim import sim
from step_sim.bins import BINS
from step_sim.errors import UnknownNameError
from step_sim.sim.layout import layout_for
from step_sim.sim.reach import solve_down

from .conftest import plain


def _warnings(physics) -> dict:
    return {i: w.number for i, w in enumerate(physics.data.warning) if w.number}


@pytest.mark.parametrize("bin_name", sorted(BINS))
@pytest.mark.parametrize("name", sim.registered())
def test_registered_scene_compiles_and_steps_without_warnings(name: str, bin_name: str) -> None:
    from step_sim.bridge.setup import stream_specs

    env = sim.load(name, seed=3, specs=stream_specs(3, sim.TASKS[name].n_boxes),
                   layout=layout_for(bin_name))  # fmt: skip
    env.reset()
    physics, task = env.physics, env.task
    assert _warnings(physics) == {}
    task.step(physics, 500)  # 1 s
    assert _warnings(physics) == {}
    assert task.slots == list(range(task.k))
    # shift the queue once: fed boxes ride the belt onto their stops and come to rest
    task.park_box(physics, task.slots[0])
    task.advance(physics, 0)
    task.step(physics, 1000)
    assert _warnings(physics) == {}
    # conveyor boxes rest against their stops, top face up
    for slot, i in enumerate(task.slots):
        pos, quat = task.boxes[i].get_pose(physics)
        assert abs(pos[0] - task.layout.conveyor_x) < 0.01
        rest = task.conveyor.rest_position(
            slot, sim.conveyor.size_in_world(task.boxes[i].spec.size_m)
        )
        assert np.linalg.norm(pos - rest) < 0.005
        np.testing.assert_allclose(np.abs(quat), np.abs(sim.BOX_QUAT), atol=3e-3)  # < 0.35 deg tilt


def test_unknown_task_lists_registered() -> None:
    with pytest.raises(UnknownNameError) as err:
        sim.load("pack_buffer4", specs=[plain(0, (1, 1, 1))])
    for name in sim.registered():
        assert name in str(err.value)


def test_bin_boxes_at_rest_drift_below_2mm(stacked_cell) -> None:
    env, stack = stacked_cell
    task, physics = env.task, env.physics
    idx = np.arange(3, 3 + len(stack))
    # boxes are 4 mm shorter than their cells, so upper layers first drop onto the lower
    task.step(physics, 250)
    start = task.box_poses(physics)[idx, :3].copy()
    task.step(physics, 1000)  # 2 s
    assert _warnings(physics) == {}
    drift = np.linalg.norm(task.box_poses(physics)[idx, :3] - start, axis=1)
    assert drift.max() < 0.002, drift.max()
    # the settled stack is asleep (island sleep is on)
    model = physics.model.ptr
    trees = [
        model.body_treeid[model.jnt_bodyid[physics.bind(task.box_joint(i)).element_id]] for i in idx
    ]
    assert np.all(physics.data.tree_asleep[trees] >= 0)


def test_sleeping_stack_wakes_when_a_box_lands(stacked_cell) -> None:
    env, stack = stacked_cell
    task, physics = env.task, env.physics
    model = physics.model.ptr

    def tree(i):
        return model.body_treeid[model.jnt_bodyid[physics.bind(task.box_joint(i)).element_id]]

    top = 3 + len(stack) - 1  # a box of the top layer, grid (6, 8, 4), size 3x4x3
    task.step(physics, 200)
    assert physics.data.tree_asleep[tree(top)] >= 0
    # drop conveyor box 0 (3x3x3) from 10 cm onto it
    spec_top, pos_top = stack[-1]
    centre = np.array(task.boxes[top].get_pose(physics)[0])
    z_top = centre[2] + spec_top.size_m[2] / 2
    half = task.boxes[0].spec.size_m[2] / 2
    task.teleport_box(physics, 0, centre[:2].tolist() + [z_top + half + 0.10])
    task.slots[0] = None
    woke = False
    for _ in range(300):
        task.step(physics, 1)
        woke |= physics.data.tree_asleep[tree(top)] < 0
    assert woke
    pos = np.array(task.boxes[0].get_pose(physics)[0])  # copy: get_pose returns live views
    assert abs(pos[2] - (z_top + half)) < 0.005  # it rests on the stack, not inside it


def test_sleeping_box_wakes_when_the_arm_touches_it() -> None:
    env = sim.load("pack_buffer1", specs=[plain(0, (3, 3, 3))])
    env.reset()
    task, physics = env.task, env.physics
    model = physics.model.ptr
    tree = model.body_treeid[model.jnt_bodyid[physics.bind(task.box_joint(0)).element_id]]
    task.step(physics, 750)  # belt stops after 1 s, box sleeps
    assert physics.data.tree_asleep[tree] >= 0
    pos = np.array(task.boxes[0].get_pose(physics)[0])  # copy: get_pose returns live views
    top = pos + [0, 0, task.boxes[0].spec.size_m[2] / 2]
    q_above, ok = solve_down(top + [0, 0, 0.05], task.layout)
    assert ok
    q_press, ok = solve_down(top - [0, 0, 0.01], task.layout, q_above)
    assert ok
    task.arm.set_joints(physics, q_above)
    acts = physics.bind(task.arm.actuators)
    woke = False
    for n in range(400):
        s = min(1.0, n / 300)
        acts.ctrl = (1 - s) * q_above + s * q_press
        task.step(physics, 1)
        woke |= physics.data.tree_asleep[tree] < 0
    assert woke
    assert np.linalg.norm(task.boxes[0].get_pose(physics)[0] - pos) < 0.05  # pushed, not flung


def test_observables() -> None:
    env = sim.load("pack_buffer3", specs=[plain(i, (2, 2, 2)) for i in range(4)])
    ts = env.reset()
    obs = ts.observation
    assert obs["joint_pos"].shape == (6,) and obs["cup_contacts"].shape == (6,)
    assert obs["box_poses"].shape == (4, 7)
    np.testing.assert_allclose(obs["joint_pos"], env.task.arm.home_qpos, atol=1e-9)
    assert obs["tool_xmat"].reshape(3, 3)[2, 2] == pytest.approx(-1.0, abs=1e-6)
    assert env.task.slots == [0, 1, 2] and env.task.fed_count == 3

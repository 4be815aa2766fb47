"""The closed loop's record (bridge/physics_record.py): what two runs must agree in."""

from step_sim.bridge.physics_record import WALL_CLOCK_KEYS, closed_block, without_wall_clock


def test_without_wall_clock_drops_only_the_machine_dependent_keys():
    rec = {"seed": 1, "sim": {"wall_s": 3.2, "render": {"fps": 5}, "sim_s": 40.0, "actions": []}}
    out = without_wall_clock(rec)
    assert set(out["sim"]) == {"sim_s", "actions"}
    assert not set(WALL_CLOCK_KEYS) & set(out["sim"])
    assert out["seed"] == 1 and rec["sim"]["wall_s"] == 3.2  # the record itself is kept


def test_the_record_names_the_head_box_the_bin_was_closed_on():
    # the loop's end under head-fits-nowhere, on the grid env it drives (no physics)
    from types import SimpleNamespace

    from step_sim.packing import PackingEnv
    from step_sim.packing.end_rules import CLOSED_REASON

    from ..packing.helpers import play_random

    closed = 0
    for seed in range(4):
        env = PackingEnv(buffer_size=3, end_rule="head-fits-nowhere")
        obs = play_random(env, seed)
        block = closed_block(SimpleNamespace(env=env, stopped=None))
        if obs["action_mask"].any():
            assert block == {"closed": {"item": env.buffer[0].id, "reason": CLOSED_REASON}}
            closed += 1
        else:
            assert block == {}
        # a loop stopped at the cell's box limit did not close the bin
        assert closed_block(SimpleNamespace(env=env, stopped="limit")) == {}
    assert closed >= 2

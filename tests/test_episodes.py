"""EpisodeSpec: validated on construction, seeded like `evaluate`, built once."""

import numpy as np
import pytest

from step_sim.episodes import EpisodeSpec
from step_sim.errors import UnknownNameError
from step_sim.packing.preference import Preference
from step_sim.seeds import episode_seeds

CHECKPOINTS = "assets/checkpoints/"


def test_seeds_are_the_evaluate_seeds_whatever_the_run_length():
    # episode i: the children of SeedSequence(seed).spawn(n)[i], for any n
    for i, child in enumerate(np.random.SeedSequence(7).spawn(4)):
        env_c, pol_c = child.spawn(2)
        env_seed, rng = int(env_c.generate_state(1)[0] >> 1), np.random.default_rng(pol_c)
        s_env, s_rng, s_phys = EpisodeSpec(seed=7, index=i).seeds()
        assert s_env == env_seed == episode_seeds(7, 4)[i].env
        assert s_rng.integers(1 << 30) == rng.integers(1 << 30)
        assert s_phys != s_env
    assert EpisodeSpec(seed=7, index=2).seeds().env == episode_seeds(7, 9)[2].env
    assert episode_seeds(7, 3, start=2)[0].env == episode_seeds(7, 9)[2].env


def test_build_makes_env_and_policy_once_and_plays_the_grid_episode():
    spec = EpisodeSpec(policy="reorient-space", buffer_size=3, seed=1)
    a, b = spec.build().play_grid(), spec.build().play_grid()
    assert a == b and a["buffer_size"] == 3 and a["seed_root"] == 1
    assert a["env"]["placement"] == "heuristic"


def test_physics_episodes_plan_with_the_tool_aware_placement():
    def placement(**kw):
        return EpisodeSpec(task="pack_buffer3", **kw).build().env.placement.name

    assert EpisodeSpec(task="pack_buffer3").k == 3
    assert placement(policy="top-face-space") == "heuristic-tool"
    assert placement(policy="top-face-space", placement="contact") == "contact"  # asked wins
    ck = "assets/checkpoints/step_k5.pt"
    assert placement(policy="step", checkpoint=ck) == "contact-tool"  # trained on contact


def test_preference_is_stored_as_floats():
    spec = EpisodeSpec(preference=[1, 0])
    assert spec.preference == Preference(1.0, 0.0)
    assert tuple(spec.preference) == (1.0, 0.0)
    np.testing.assert_array_equal(spec.build().preference, [1.0, 0.0])


def test_the_slot_checkpoint_plays_its_physics_rows_grid_twin():
    """The real-world table's step-measured-slot row, on the grid: the shipped checkpoint
    loads, plans with the slot table (its costs in the record) and packs."""
    table = "assets/costs/measured_slot.json"
    spec = EpisodeSpec(policy="step", checkpoint="assets/checkpoints/step_measured_slot_k3.pt",
                       task="pack_buffer3", cost_model=table, preference=(0.9, 0.1),
                       max_items=10, cell_reach=False)  # fmt: skip
    rec = spec.build().play_grid()
    assert len(rec["placements"]) >= 5 and rec["total_time"] > 0
    assert "slot" in rec["cost_model"]


def test_the_height_checkpoint_plans_with_the_height_term():
    """The real-world table's step-measured-height row on the grid: the shipped checkpoint
    loads and plans with the height table, whose costs depend on each placement's height."""
    spec = EpisodeSpec(policy="step", checkpoint="assets/checkpoints/step_measured_height_k3.pt",
                       task="pack_buffer3", cost_model="assets/costs/measured_height.json",
                       preference=(0.75, 0.25), max_items=10, cell_reach=False)  # fmt: skip
    rec = spec.build().play_grid()
    assert len(rec["placements"]) >= 5 and rec["total_time"] > 0
    assert rec["cost_model"]["height"]["per_cell"] < 0


def test_the_end_rule_is_part_of_the_spec_its_env_and_its_record_name():
    from step_sim.episodes import EpisodeSpec
    from step_sim.errors import UnknownNameError

    plain = EpisodeSpec(policy="reorient-time", buffer_size=3)
    head = EpisodeSpec(policy="reorient-time", buffer_size=3, end_rule="head-fits-nowhere")
    ep = head.build()
    assert ep.env.config.end_rule.value == "head-fits-nowhere"
    rec = ep.play_grid()
    assert rec["env"]["end_rule"] == "head-fits-nowhere"
    assert len(rec["placements"]) <= len(plain.build().play_grid()["placements"])
    assert plain.stem("heuristic") != head.stem("heuristic")
    assert "end_rule" not in plain.inputs("heuristic")  # older runs keep their names
    with pytest.raises(UnknownNameError, match="none-fits"):
        EpisodeSpec(end_rule="never")
    # the physical cell plays it too: it closes its bin on the head box
    cell = EpisodeSpec(task="pack_buffer3", end_rule="head-fits-nowhere")
    assert cell.build().env.config.end_rule.value == "head-fits-nowhere"
    assert cell.stem("reorient-space") != EpisodeSpec(task="pack_buffer3").stem("reorient-space")


def test_the_bin_defaults_by_kind_and_names_only_other_runs():
    grid = EpisodeSpec(policy="reorient-space", buffer_size=3)
    physics = EpisodeSpec(policy="reorient-space", task="pack_buffer3")
    paper_cell = EpisodeSpec(policy="reorient-space", task="pack_buffer3", bin="paper")
    assert grid.grid_bin.name == "paper" and physics.grid_bin.name == "whole"
    assert "bin" not in grid.inputs("heuristic")  # older runs keep their names
    assert "bin" not in paper_cell.inputs("heuristic-tool")
    assert physics.inputs("heuristic-tool")["bin"] == "whole"
    assert physics.stem("heuristic-tool") != paper_cell.stem("heuristic-tool")
    opts = physics.env_options()
    assert opts["bin_size"] == (11, 14, 10) and len(opts["keep_out"]) == 2
    whole_grid = EpisodeSpec(policy="reorient-space", buffer_size=3, bin="whole")
    rec = whole_grid.build().play_grid()
    assert rec["bin"] == "whole" and rec["bin_size"] == [11, 14, 10]
    with pytest.raises(UnknownNameError, match="unknown bin 'pallet'; allowed: paper, whole"):
        EpisodeSpec(bin="pallet")


def test_faces_say_what_the_env_offers_whatever_the_policy_grasps():
    from step_sim.packing import FACES, PRINCIPAL_FACES

    own = EpisodeSpec(policy="reorient-space", buffer_size=3, seed=2)
    every = EpisodeSpec(policy="reorient-space", buffer_size=3, seed=2, faces=list(FACES))
    assert own.build().env.config.faces == PRINCIPAL_FACES  # default: the policy's faces
    assert every.faces == FACES and every.build().env.config.faces == FACES
    assert EpisodeSpec(faces="top").faces == ("top",)
    assert "faces" not in own.inputs("heuristic")  # the commands' record names stay
    assert own.stem("heuristic") != every.stem("heuristic")
    # no policy: every face and the heuristic module unless the spec names them
    assert EpisodeSpec().make_env().config.faces == FACES
    assert EpisodeSpec(placement="contact").make_env().placement.name == "contact"


def test_policy_options_reach_the_factory_and_the_inputs():
    spec = EpisodeSpec(
        policy="teacher", buffer_size=3, policy_options={"key_unit": 2.5, "horizon": 0}
    )
    assert spec.policy_options == (("horizon", 0), ("key_unit", 2.5))  # sorted pairs
    assert spec == EpisodeSpec(policy="teacher", buffer_size=3,
                               policy_options=[("key_unit", 2.5), ("horizon", 0)])  # fmt: skip
    policy = spec.build().policy
    assert (policy.horizon, policy.key_unit) == (0, 2.5)
    assert spec.inputs("heuristic")["policy_options"] == {"horizon": 0, "key_unit": 2.5}
    assert "policy_options" not in EpisodeSpec(policy="teacher").inputs("heuristic")


def test_a_learned_placement_takes_the_named_network():
    from pathlib import Path

    ck = CHECKPOINTS + "gopt_placement.pt"
    spec = EpisodeSpec(policy="top-face-space", buffer_size=1, placement="learned-contactkey",
                       placement_checkpoint=ck)  # fmt: skip
    module = spec.build().env.placement
    assert module.name == "learned-contactkey" and module.checkpoint == Path(ck)
    assert "placement_checkpoint_sha256" in spec.inputs(module.name)


def test_play_run_plays_the_runs_episodes_as_evaluate_does():
    spec = EpisodeSpec(policy="reorient-time", buffer_size=3, seed=4, index=1)
    episode = spec.build()
    recs = episode.play_run(2)
    assert recs == [episode.play_grid(s) for s in episode_seeds(4, 2, start=1)]
    assert recs[0]["items"] == EpisodeSpec(policy="reorient-time", buffer_size=3, seed=4,
                                           index=1).build().play_grid()["items"]  # fmt: skip
    assert "seed_root" not in recs[0]


def test_the_seal_scale_is_an_input_only_off_the_shipped_seal_and_the_mask_reads_it():
    # the grid-only twins without the reach check (tests/control/test_slot_reach.py), which
    # would build a reach cell per box size
    cell = {"policy": "reorient-space", "task": "pack_buffer3", "seed": 2, "cell_reach": False}
    shipped = EpisodeSpec(**cell)
    same = EpisodeSpec(**cell, seal_scale=1)
    weak = EpisodeSpec(**cell, seal_scale=0.7)
    assert "seal_scale" not in shipped.inputs("heuristic-tool")  # older runs keep their names
    assert same.stem("heuristic-tool") == shipped.stem("heuristic-tool")
    assert weak.inputs("heuristic-tool")["seal_scale"] == 0.7
    assert weak.stem("heuristic-tool") != shipped.stem("heuristic-tool")
    ep = weak.build()
    assert ep.env.config.face_filter.seal_scale == 0.7
    rec = ep.play_grid()  # the grid-only twin plans with the same mask
    assert rec["env"]["face_filter"] == "cell-grip-seal0.7-creep"
    assert shipped.build().env.config.face_filter.seal_scale == 1.0


def test_a_physics_env_masks_by_the_cells_reach_unless_told_not_to():
    physics = EpisodeSpec(policy="reorient-space", task="pack_buffer3")
    reach = physics.env_options()["slot_filter"]
    assert (reach.name, reach.bin, reach.task) == ("cell-reach", "whole", "pack_buffer3")
    assert physics.inputs("heuristic-tool")["cell_reach"] is True
    off = EpisodeSpec(policy="reorient-space", task="pack_buffer3", cell_reach=False)
    assert off.env_options()["slot_filter"] is None
    assert "cell_reach" not in off.inputs("heuristic-tool")  # the older runs' names
    assert off.stem("heuristic-tool") != physics.stem("heuristic-tool")
    assert EpisodeSpec(policy="reorient-space").env_options()["slot_filter"] is None

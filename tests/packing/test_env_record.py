"""The env's episode record (packing/env_record.py): optional keys only where they differ
from what older records played, and what the closed loop's edits did."""

import numpy as np

from step_sim.packing import PackingEnv, validate_record
from step_sim.packing.env_record import episode_record

OPTIONAL = {"bin", "keep_out", "obstacles", "removed"}


def _play(env, steps: int) -> None:
    obs, _ = env.reset(seed=3)
    for _ in range(steps):
        obs, *_ = env.step(int(np.flatnonzero(obs["action_mask"])[0]))


def test_a_plain_episode_writes_no_optional_key_and_validates():
    env = PackingEnv(buffer_size=3)
    _play(env, 4)
    rec = episode_record(env, "first-valid", (0.5, 0.5))
    assert rec == env.record("first-valid", (0.5, 0.5))
    assert "bin" in rec and rec["bin"] == "paper"  # the paper's grid is named
    assert not (OPTIONAL - {"bin"}) & set(rec)
    assert "end_rule" not in rec["env"] and "face_filter" not in rec["env"]
    assert [p["item"] for p in rec["placements"]] == [p.item for p in env.placements]
    validate_record(rec)


def test_the_edits_are_listed_and_a_removal_keeps_its_time():
    env = PackingEnv(buffer_size=3)
    _play(env, 3)
    before = env.bin.copy()
    obs, *_ = env.step(int(np.flatnonzero(env.action_mask)[0]))
    cost = env.placements[-1].time_cost
    env.withdraw_last(before, block=((0, 0, 5), (1, 1, 6)), reason="tipped")
    env.obstruct(((9, 9, 9), (10, 10, 10)), env.placements[0].item, "moved")
    rec = episode_record(env, "first-valid", (0.5, 0.5))
    assert rec["removed"][-1]["reason"] == "tipped"
    assert rec["removed"][-1]["time_cost"] == cost
    assert rec["obstacles"] == env.obstacles and len(rec["obstacles"]) == 1
    assert rec["total_time"] == env.total_time + cost
    validate_record(rec)

"""`step-sim bench sim --quick` produces the documented JSON (no timing assertions)."""

from __future__ import annotations

import argparse
import json

from step_sim.sim import bench


def test_bench_quick_json() -> None:
    res = bench.run(argparse.Namespace(quick=True, seed=0, json=None))
    json.dumps(res)  # serializable
    phys = res["physics"]
    assert phys["rtf_sleep_on"] > 0 and phys["rtf_sleep_off"] > 0
    # with sleep on only the arm stays awake; with it off every box tree is awake
    assert phys["awake_trees_sleep_on"] < phys["awake_trees_sleep_off"]
    assert res["scene"]["boxes_in_bin"] == 30
    s = res["suction"]
    a = [next(iter(s[c]["detach_accel_mps2"].values())) for c in ("smooth", "taped", "labeled")]
    assert a[0] > a[1] > a[2]
    assert "fps" in res["render"] or "error" in res["render"]

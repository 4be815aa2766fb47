"""`step-sim demo`: its default episode shows a reorientation (a side-face pick)."""

import json

from step_sim.cli import main


def test_the_default_demo_reorients_a_box(tmp_path):
    assert main(["demo", "--out", str(tmp_path), "--no-video"]) == 0
    (path,) = tmp_path.glob("*-sim.json")
    actions = json.loads(path.read_text())["sim"]["actions"]
    assert len(actions) == 4
    assert any(a["face"] != "top" and a["outcome"] == "placed" for a in actions)

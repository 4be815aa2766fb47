"""`step-sim evaluate` record names: unique for every input, the checkpoint named by path
and hash (issue 31, row 7)."""

from __future__ import annotations

import json
import shutil

import step_sim.policies
from step_sim.cli import main
from step_sim.packing import load_records, validate_record
from step_sim.packing.baselines import TopFaceSpacePolicy


def test_checkpoints_of_one_stem_get_their_own_records(tmp_path, monkeypatch):
    """`--checkpoint a/step.pt` then `--checkpoint b/step.pt` into one --records."""
    for folder, source in (("a", "step_moppo_k1.pt"), ("b", "step_margin_k1.pt")):
        (tmp_path / folder).mkdir()
        shutil.copy(f"assets/checkpoints/{source}", tmp_path / folder / "step.pt")
    made = []

    def fake_policy(name, **kwargs):  # the names are the point, not the network
        made.append(kwargs["checkpoint"])
        return TopFaceSpacePolicy()

    monkeypatch.setattr(step_sim.policies, "make_policy", fake_policy)
    out = tmp_path / "recs"
    base = ["evaluate", "--policy", "step", "--buffer", "1", "--episodes", "1"]
    for folder in ("a", "b"):
        ckpt = str(tmp_path / folder / "step.pt")
        assert main([*base, "--checkpoint", ckpt, "--records", str(out)]) == 0
    assert len(made) == 2
    files = sorted(out.glob("*.json"))
    assert len(files) == 2, files
    named = {}
    for path in files:
        (rec,) = load_records(path)
        validate_record(rec)
        named[rec["checkpoint"]["path"]] = rec["checkpoint"]["sha256"]
    assert set(named) == {str(tmp_path / "a" / "step.pt"), str(tmp_path / "b" / "step.pt")}
    assert len(set(named.values())) == 2
    # the same inputs again: the same name (the run is reproducible, not duplicated)
    ckpt = str(tmp_path / "a" / "step.pt")
    assert main([*base, "--checkpoint", ckpt, "--records", str(out)]) == 0
    assert len(list(out.glob("*.json"))) == 2
    # an edited checkpoint under the same path is another input
    (tmp_path / "a" / "step.pt").write_bytes(b"x" + (tmp_path / "a" / "step.pt").read_bytes())
    assert main([*base, "--checkpoint", ckpt, "--records", str(out)]) == 0
    assert len(list(out.glob("*.json"))) == 3


def test_episode_counts_and_preferences_are_inputs_of_the_name(tmp_path):
    out = tmp_path / "recs"
    base = ["evaluate", "--policy", "top-face-space", "--buffer", "1", "--records", str(out)]
    for extra in (
        ["--episodes", "1"],
        ["--episodes", "2"],
        ["--episodes", "1", "--preference", "0.9,0.1"],
    ):
        assert main([*base, *extra]) == 0
    assert len(list(out.glob("*.json"))) == 3
    assert all(json.loads(p.read_text())["episodes"] for p in out.glob("*.json"))

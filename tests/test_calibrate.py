"""The calibration plan (step_sim/calibrate/plan.py), the shipped table and one trial."""

from pathlib import Path

import numpy as np
import pytest

from step_sim.calibrate import check_plan, parse_levels, plan_trials, quick_plan, run_trial
from step_sim.cartons import MASS_CLASSES, carton_mass, mass_class
from step_sim.errors import ConfigError
from step_sim.packing import PackingEnv, TableCost
from step_sim.packing.faces import placed_size

from .test_calibrate_checkpoint import fake_trial

SHIPPED = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured.json"
FACES = ("top", "front", "back", "left", "right")


def test_trial_plan_is_seeded_and_covers_face_x_surface_x_mass_class():
    a, b = plan_trials(2, seed=5, low_trials=2), plan_trials(2, seed=5, low_trials=2)
    assert a == b and a != plan_trials(2, seed=6, low_trials=2)
    low = [t for t in a if t.get("size_class") == "low"]
    a = [t for t in a if t.get("size_class") is None]
    combos = {(t["face"], t["category"], t["mass_class"]) for t in a}
    assert len(combos) == 5 * 3 * 3 and len(a) == 2 * len(combos)
    assert {t["level"] for t in a} == {0}  # one start level: the load rule chooses
    for t in a:
        assert all(1 <= d <= 5 for d in t["dims"]) and t["position"][2] == 0
        # the box's mass (as the cell builds it) is in the trial's class
        assert mass_class(carton_mass(t["dims"])) == t["mass_class"]
        assert t["mass_kg"] == pytest.approx(carton_mass(t["dims"]), abs=1e-4)
        sx, sy, _ = placed_size(tuple(t["dims"]), t["face"], False)
        assert t["position"][0] + sx <= 10 and t["position"][1] + sy <= 10
    # low-box trials: per side face 2 boxes one cell high x 3 categories at level 0
    assert {(t["face"], t["category"]) for t in low} == {
        (f, c) for f in ("front", "back", "left", "right") for c in (0, 1, 2)
    }
    assert len(low) == 4 * 2 * 3 and {t["level"] for t in low} == {0}
    for t in low:
        sx, sy, _ = placed_size(tuple(t["dims"]), t["face"], False)
        assert t["dims"][2] == 1 and sy == 1  # the face is one cell high
    # the main plan does not depend on the number of low trials
    assert [t for t in plan_trials(2, 5, low_trials=0)] == a


def test_a_level_sweep_runs_each_box_in_every_surface_and_level():
    plan = plan_trials(1, seed=0, levels=(0, 2, 4), low_trials=0)
    assert len(plan) == 5 * 3 * 3 * 3
    boxes: dict = {}
    for t in plan:
        boxes.setdefault((t["face"], t["mass_class"]), set()).add(
            (tuple(t["dims"]), tuple(t["position"]))
        )
    assert len(boxes) == 5 * len(MASS_CLASSES)
    assert all(len(v) == 1 for v in boxes.values())  # paired: one box per face x class
    # and the faces of a class share their box (each face its own target)
    for cls in MASS_CLASSES:
        assert len({d for f in FACES for d, _ in boxes[(f, cls)]}) == 1


def test_every_face_of_a_class_is_tried_on_the_same_boxes():
    plan = plan_trials(6, seed=3, low_trials=0)
    for cls in MASS_CLASSES:
        per_face = [
            [tuple(t["dims"]) for t in plan if t["mass_class"] == cls and t["face"] == f
             and t["category"] == 0]
            for f in FACES
        ]  # fmt: skip
        assert all(len(dims) == 6 for dims in per_face)
        assert all(dims == per_face[0] for dims in per_face)  # the same boxes, in order


def test_quick_plan_is_three_small_light_top_face_trials():
    plan = quick_plan(0)
    assert [(t["face"], t["category"], t["level"]) for t in plan] == [
        ("top", 0, 0), ("top", 1, 0), ("top", 2, 0),
    ]  # fmt: skip
    assert all(t["mass_class"] == "light" and max(t["dims"]) <= 3 for t in plan)


@pytest.mark.parametrize(
    "args, message",
    [
        ((0, (0,)), "--trials must be an integer >= 1, got 0"),
        ((2, ()), "--levels needs at least one"),
        ((2, (0, 0)), "repeats a level"),
        ((2, (0,), -1), "--low-trials must be an integer >= 0"),
        ((2, (9,)), "speed level"),
    ],
)
def test_bad_plan_inputs_are_refused_in_one_line(args, message):
    with pytest.raises(ConfigError, match=message):
        check_plan(*args)


def test_levels_parse_and_range_check():
    assert parse_levels("0,2,4") == (0, 2, 4)
    with pytest.raises(ConfigError, match="must be integers"):
        parse_levels("0,x")


def test_shipped_table_loads_into_table_cost_and_changes_env_time_costs():
    table = TableCost.from_json(SHIPPED)
    assert table.scale > 0
    assigned = PackingEnv(buffer_size=3, cost_model="assigned")
    measured = PackingEnv(buffer_size=3, cost_model=f"table:{SHIPPED}")
    oa, _ = assigned.reset(seed=1)
    om, _ = measured.reset(seed=1)
    np.testing.assert_array_equal(oa["item_faces"], om["item_faces"])  # same items
    ta, tm = oa["time_costs"][oa["item_mask"] > 0], om["time_costs"][om["item_mask"] > 0]
    assert not np.allclose(ta, tm)
    assert np.all(tm > 0)  # seconds, every face costs time


@pytest.mark.slow
def test_one_trial_runs_in_physics():
    (t,) = [x for x in quick_plan(0) if x["category"] == 0]
    res = run_trial(t)
    assert res["total_s"] > 0 and isinstance(res["placed"], bool)
    assert res["level_used"] is None or res["level_used"] >= t["level"]


def test_a_trial_cell_is_compiled_once_per_box_size_and_resurfaced_per_category():
    from step_sim.calibrate import trial

    trial._ENVS.clear()
    smooth = trial.env_for((1, 2, 3), 0)
    taped = trial.env_for((1, 2, 3), 1)
    assert taped is smooth and len(trial._ENVS) == 1
    assert set(taped.task.boxes[0].spec.surfaces.values()) == {1}
    assert trial.env_for((1, 2, 2), 1) is not smooth
    trial._ENVS.clear()


def test_a_trial_on_a_used_cell_gives_the_record_of_a_fresh_cell():
    from step_sim.calibrate import trial

    t0, t1, _ = quick_plan(0)  # smooth and taped: one cell, resurfaced between them
    trial._ENVS.clear()
    fresh = trial.run_trial(t1)
    trial._ENVS.clear()
    trial.run_trial(t0)
    used = trial.run_trial(t1)
    trial._ENVS.clear()
    fresh.pop("wall_s"), used.pop("wall_s")
    assert used == fresh


def _git(cwd, *args):
    import subprocess

    return subprocess.run(["git", *args], cwd=cwd, capture_output=True, text=True).stdout


def test_provenance_is_the_package_checkout_with_git_hooks_off(tmp_path, monkeypatch):
    """Issue 31 row 11: run inside another repository whose core.fsmonitor is a command."""
    from step_sim.calibrate.run import PACKAGE_ROOT, checkout_commit

    other = tmp_path / "other"
    other.mkdir()
    marker = tmp_path / "fsmonitor-ran"
    _git(other, "init", "-q")
    _git(other, "-c", "user.email=a@b", "-c", "user.name=a", "commit", "-q", "--allow-empty",
         "-m", "other")  # fmt: skip
    _git(other, "config", "core.fsmonitor", f"touch {marker}")
    monkeypatch.chdir(other)
    got = checkout_commit()
    assert not marker.exists()
    own = _git(PACKAGE_ROOT, "rev-parse", "--short", "HEAD").strip()
    assert own and got.removesuffix("-dirty") == own
    assert not got.startswith(_git(other, "rev-parse", "--short", "HEAD").strip())


def test_a_package_outside_its_checkout_is_named_by_its_sources(tmp_path):
    import shutil

    from step_sim.calibrate.run import PACKAGE_ROOT, checkout_commit, source_hash

    copy = tmp_path / "site"
    shutil.copytree(PACKAGE_ROOT / "step_sim", copy / "step_sim",
                    ignore=shutil.ignore_patterns("__pycache__"))  # fmt: skip
    got = checkout_commit(copy)
    assert got == f"source-{source_hash(copy)}" and got != "unknown"
    (copy / "step_sim" / "cli.py").write_text("# changed\n")
    assert checkout_commit(copy) != got  # other code, another identity: a resume refuses


def test_a_calibration_at_a_seal_scale_plans_it_into_every_trial_and_its_source(monkeypatch):
    import step_sim.calibrate.run as run

    seen = []
    monkeypatch.setattr(run, "run_trial", lambda t: seen.append(t) or fake_trial(t))
    monkeypatch.setattr(run, "checkout_commit", lambda: "abc1234")
    quiet = {"log": lambda *_: None, "low_trials": 0}
    table, results, _ = run.calibrate(1, 0, 1, seal_scale=0.7, **quiet)
    assert seen and all(t["seal_scale"] == 0.7 for t in seen)
    assert all(r["seal_scale"] == 0.7 for r in results)
    assert table["source"]["seal_scale"] == 0.7
    seen.clear()
    shipped, _, _ = run.calibrate(1, 0, 1, **quiet)  # the shipped seal: plan and source as before
    assert "seal_scale" not in shipped["source"] and not any("seal_scale" in t for t in seen)
    from step_sim.calibrate.checkpoint import trial_key

    assert sorted(map(trial_key, seen)) == sorted(map(trial_key, plan_trials(1, 0, low_trials=0)))


@pytest.mark.parametrize("scale", [0.0, 2.5, float("nan")])
def test_a_seal_scale_out_of_range_is_refused_before_any_trial(scale, monkeypatch):
    import step_sim.calibrate.run as run

    def refuse(_t):
        raise AssertionError("a trial ran despite a bad seal scale")

    monkeypatch.setattr(run, "run_trial", refuse)
    with pytest.raises(ConfigError, match=r"seal scale .* outside \(0, 2.222\]"):
        run.calibrate(1, 0, 1, seal_scale=scale, log=lambda *_: None, low_trials=0)


def test_a_trial_at_a_seal_scale_runs_on_a_cell_gripping_with_that_seal():
    from step_sim.calibrate import trial
    from step_sim.sim.gripper import SealModel

    trial._ENVS.clear()
    shipped = trial.env_for((1, 2, 3), 1)
    weak = trial.env_for((1, 2, 3), 1, 0.7)
    assert weak is not shipped and len(trial._ENVS) == 2
    assert shipped.task.gripper.seal == SealModel()
    assert weak.task.gripper.seal == SealModel.scaled(0.7)
    assert trial.trial_seal_scale({"face": "top"}) == 1.0
    assert trial.trial_seal_scale({"seal_scale": 0.7}) == 0.7
    trial._ENVS.clear()


def test_a_whole_bin_plan_targets_its_floor_off_the_kept_out_blocks():
    from step_sim.bins import BINS
    from step_sim.calibrate.plan import trial_bin

    whole = BINS["whole"]
    plan = plan_trials(20, 0, bin_name="whole")
    assert len(plan) == len(plan_trials(20, 0)) and all(trial_bin(t) == "whole" for t in plan)
    assert (
        all(trial_bin(t) == "paper" for t in plan_trials(1, 0))
        and "bin" not in plan_trials(1, 0)[0]
    )
    free = np.ones(whole.size[:2], bool)
    for lo, hi in whole.keep_out:
        free[lo[0] : hi[0], lo[1] : hi[1]] = False
    reach = np.zeros(2, int)
    for t in plan:
        x, y, z = t["position"]
        sx, sy, _ = placed_size(t["dims"], t["face"], False)
        assert z == 0 and x + sx <= whole.size[0] and y + sy <= whole.size[1]
        assert free[x : x + sx, y : y + sy].all(), t  # no target on a corner block
        reach = np.maximum(reach, (x + sx, y + sy))
    assert tuple(reach) == whole.size[:2]  # beyond the paper's 10 x 10
    with pytest.raises(ConfigError, match="unknown bin"):
        plan_trials(1, 0, bin_name="cube")


def test_a_whole_bin_trial_runs_in_the_cell_laid_out_for_that_bin():
    from step_sim.calibrate import trial

    trial._ENVS.clear()
    (t,) = [x for x in quick_plan(0, "whole") if x["category"] == 0]
    res = run_trial(t)
    (env,) = trial._ENVS.values()
    assert env.task.layout.grid == (11, 14, 10) and env.task.layout.keep_out
    assert res["bin"] == "whole" and res["placed"], res
    trial._ENVS.clear()

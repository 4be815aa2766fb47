"""Fidelity of the fast cell: a reference set played by a baseline and a candidate variant.

The reference set (issue "a fast cell"): ``--episodes`` closed-loop pack_buffer3 episodes
of ``reorient-space`` on root seed ``--seed`` (default 7: never used to tune the cell or
the fast paths, which were checked on seeds 0-3), and ``--trials`` calibration trials
drawn (seeded) from the shipped plan (``calibrate.plan.plan_trials(20, 0)``, 948 trials).
Each is played by both variants; per action and per trial the script compares the typed
outcome and the measured seconds, and per episode the record.

Variants: ``legacy`` (``control.cell_paths.LEGACY``, the cell's MJCF as it is) and
``fast`` (``FAST``); ``fast-sleep-X`` is ``FAST`` with the model's ``sleep_tolerance``
set to X after compile (a physics change, probed here before it is adopted).

Each finished episode or trial is stored under ``--out`` (one JSON per item and variant)
and a rerun skips what is stored, so an interrupted run resumes. Writes
``physics_speed.json`` and the markdown table ``physics_speed.md`` beside the paper-free
figures in ``experiments/results/``.

    python experiments/physics_speed.py [--episodes 10] [--trials 200] [--candidate fast]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import time
from pathlib import Path

import numpy as np
from common import RESULTS, shown

from step_sim.files import write_text
from step_sim.stats import bootstrap_mean, wilson


def variant(name: str):
    """(CellPaths, physics overrides) of a variant name."""
    from step_sim.control.cell_paths import FAST, LEGACY
    from step_sim.errors import unknown_name

    if name == "legacy":
        return LEGACY, {}
    if name == "fast":
        return FAST, {}
    if name.startswith("fast-sleep-"):
        return FAST, {"sleep_tolerance": float(name.removeprefix("fast-sleep-"))}
    raise unknown_name("variant", name, ["legacy", "fast", "fast-sleep-<tolerance>"])


@contextlib.contextmanager
def physics_overrides(overrides: dict):
    """Set model options on every cell compiled inside (``PackingTask.after_compile``)."""
    from step_sim.sim.task import PackingTask

    if not overrides:
        yield
        return
    orig = PackingTask.after_compile

    def after_compile(self, physics, random_state):
        orig(self, physics, random_state)
        for key, value in overrides.items():
            setattr(physics.model.ptr.opt, key, value)

    PackingTask.after_compile = after_compile
    try:
        yield
    finally:
        PackingTask.after_compile = orig


def play_episode(seed: int, index: int, name: str) -> dict:
    from step_sim.bridge.closed_loop import run_closed_loop
    from step_sim.bridge.physics_record import without_wall_clock
    from step_sim.episodes import EpisodeSpec

    paths, overrides = variant(name)
    spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", seed=seed, index=index)
    with physics_overrides(overrides):
        t0 = time.perf_counter()
        res = run_closed_loop(spec.build(), paths=paths)
    rec = without_wall_clock(res.record)
    return {"record": rec, "loop_s": res.timings["loop"], "wall_s": time.perf_counter() - t0}


def play_trial(trial: dict, name: str) -> dict:
    from step_sim.calibrate.trial import clear_cells, env_for, execute_trial

    paths, overrides = variant(name)
    with physics_overrides(overrides):
        t0 = time.perf_counter()
        clear_cells()  # a fresh cell per trial and variant: the cache would carry options over
        m, _ = execute_trial(env_for(trial["dims"], trial["category"]), trial, paths=paths)
    return {
        "outcome": m.outcome.value,
        "total_s": float(m.total_s),
        "placed": bool(m.released),
        "wall_s": time.perf_counter() - t0,
    }


def stored(path: Path, make) -> dict:
    """``path``'s JSON, or ``make()`` written there first (the resume rule)."""
    if path.is_file():
        return json.loads(path.read_text())
    out = make()
    write_text(path, json.dumps(out))
    return out


def compare(base: list[dict], cand: list[dict]) -> dict:
    """Outcome agreement and the difference of measured seconds, item by item."""
    same = [a["outcome"] == b["outcome"] for a, b in zip(base, cand, strict=True)]
    ta = np.array([a["total_s"] for a in base])
    tb = np.array([b["total_s"] for b in cand])
    rel = np.abs(tb - ta) / np.maximum(ta, 1e-9)
    ci = wilson(int(sum(same)), len(same))
    return {
        "n": len(same),
        "outcome_agree": int(sum(same)),
        "outcome_agree_rate": round(sum(same) / len(same), 4),
        "outcome_agree_ci95": [round(float(ci.lo), 4), round(float(ci.hi), 4)],
        "mean_abs_diff_s": round(float(np.mean(np.abs(tb - ta))), 4),
        "mean_abs_rel_diff": round(float(np.mean(rel)), 5),
        "max_abs_diff_s": round(float(np.max(np.abs(tb - ta))), 4),
        "identical_seconds": bool(np.array_equal(ta, tb)),
    }


def action_rows(rec: dict) -> list[dict]:
    return [{"outcome": a["outcome"], "total_s": a["total_s"]} for a in rec["sim"]["actions"]]


def aligned_prefix(a: dict, b: dict) -> tuple[list[dict], list[dict]]:
    """The two records' actions up to the first decision that differs (item, face, cell):
    once physics settles a box elsewhere, later decisions differ and their actions are
    not the same action any more."""
    out_a, out_b = [], []
    for x, y in zip(a["sim"]["actions"], b["sim"]["actions"], strict=False):
        if (x["item"], x["face"], x["cell"]) != (y["item"], y["face"], y["cell"]):
            break
        out_a.append({"outcome": x["outcome"], "total_s": x["total_s"]})
        out_b.append({"outcome": y["outcome"], "total_s": y["total_s"]})
    return out_a, out_b


def episode_summary(recs: list[dict]) -> dict:
    """Per-episode figures of one variant: utilization, actions, placed share."""
    util = [float(r["utilization"]) for r in recs]
    acts = [len(r["sim"]["actions"]) for r in recs]
    placed = sum(r["sim"]["outcomes"]["placed"] for r in recs)
    ci = wilson(int(placed), int(sum(acts)))
    return {
        "utilization": bootstrap_mean(util).to_json(4),
        "actions": int(sum(acts)),
        "placed": int(placed),
        "placed_rate_ci95": [round(float(ci.lo), 4), round(float(ci.hi), 4)],
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--trials", type=int, default=200)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--baseline", default="legacy")
    ap.add_argument("--candidate", default="fast")
    ap.add_argument("--out", type=Path, default=RESULTS / "physics_speed")
    ap.add_argument("--name", default="physics_speed", help="stem of the .md / .json")
    args = ap.parse_args()
    variant(args.baseline), variant(args.candidate)  # unknown names fail before any work
    from step_sim.calibrate.plan import plan_trials

    plan = plan_trials(20, 0)
    pick = np.random.default_rng(np.random.SeedSequence(args.seed).spawn(4)[3])
    chosen = sorted(pick.choice(len(plan), size=min(args.trials, len(plan)), replace=False))
    results: dict = {v: {"episodes": [], "trials": []} for v in (args.baseline, args.candidate)}
    for i in range(args.episodes):
        for v in results:
            path = args.out / v / f"episode_s{args.seed}_e{i}.json"
            results[v]["episodes"].append(
                stored(path, lambda i=i, v=v: play_episode(args.seed, i, v))
            )
            print(f"episode {i} {v}: {results[v]['episodes'][-1]['loop_s']:.1f} s", flush=True)
    for j in chosen:
        for v in results:
            path = args.out / v / f"trial_{j}.json"
            results[v]["trials"].append(stored(path, lambda j=j, v=v: play_trial(plan[j], v)))
    b, c = results[args.baseline], results[args.candidate]
    acts_b = [a for e in b["episodes"] for a in action_rows(e["record"])]
    acts_c = [a for e in c["episodes"] for a in action_rows(e["record"])]
    same_records = [
        e["record"] == f["record"] for e, f in zip(b["episodes"], c["episodes"], strict=True)
    ]
    prefix_b, prefix_c = [], []
    for e, f in zip(b["episodes"], c["episodes"], strict=True):
        pb, pc = aligned_prefix(e["record"], f["record"])
        prefix_b += pb
        prefix_c += pc
    out = {
        "baseline": args.baseline,
        "candidate": args.candidate,
        "seed": args.seed,
        "episodes": args.episodes,
        "trials": [int(j) for j in chosen],
        "identical_records": int(sum(same_records)),
        "actions": compare(acts_b, acts_c) if len(acts_b) == len(acts_c) else None,
        "actions_counts": [len(acts_b), len(acts_c)],
        "aligned_actions": compare(prefix_b, prefix_c) if prefix_b else None,
        "episode_figures": {
            v: episode_summary([e["record"] for e in r["episodes"]]) for v, r in results.items()
        },
        "calibration": compare(b["trials"], c["trials"]) if chosen else None,
        "loop_s": {
            v: {
                "sum": round(sum(e["loop_s"] for e in r["episodes"]), 1),
                "mean_ci95": bootstrap_mean([e["loop_s"] for e in r["episodes"]]).to_json(2),
            }
            for v, r in results.items()
        },  # fmt: skip
        "trial_wall_s": {
            v: round(sum(t["wall_s"] for t in r["trials"]), 1) for v, r in results.items()
        },
        "utilization": {
            v: [round(float(e["record"]["utilization"]), 4) for e in r["episodes"]]
            for v, r in results.items()
        },
    }
    write_text(RESULTS / f"{args.name}.json", json.dumps(out, indent=1) + "\n")
    write_text(RESULTS / f"{args.name}.md", table(out) + "\n")
    print(table(out))


def table(out: dict) -> str:
    a, c = out["actions"], out["calibration"]
    lines = [
        f"# Fidelity of the fast cell: {out['candidate']} against {out['baseline']}",
        "",
        f"Reference set: {out['episodes']} closed-loop pack_buffer3 episodes of "
        f"reorient-space on root seed {out['seed']} and {len(out['trials'])} calibration "
        "trials drawn from the shipped 948-trial plan "
        f"(`python experiments/physics_speed.py --candidate {out['candidate']}`; "
        f"stored runs in `{shown(RESULTS / 'physics_speed')}`).",
        "",
        "| set | n | outcome agrees | 95 % interval | mean abs diff (s) | mean abs rel diff | max abs diff (s) |",
        "|---|---|---|---|---|---|---|",
    ]
    rows = (("episode actions", a), ("episode actions up to the first different decision",
            out["aligned_actions"]), ("calibration trials", c))  # fmt: skip
    for label, row in rows:
        if row is None:
            lines.append(f"| {label} | counts differ: {out['actions_counts']} | | | | | |")
            continue
        lo, hi = row["outcome_agree_ci95"]
        lines.append(
            f"| {label} | {row['n']} | {row['outcome_agree']} ({100 * row['outcome_agree_rate']:.1f} %) "
            f"| {100 * lo:.1f}-{100 * hi:.1f} % | {row['mean_abs_diff_s']:.4f} "
            f"| {100 * row['mean_abs_rel_diff']:.3f} % | {row['max_abs_diff_s']:.4f} |"
        )
    lines += [
        "",
        f"Identical episode records (every key but wall clock): {out['identical_records']} of {out['episodes']}.",
        "",
        "| variant | utilization (mean [95 %]) | actions | placed | placed share 95 % |",
        "|---|---|---|---|---|",
    ]
    for v, f in out["episode_figures"].items():
        u = f["utilization"]
        lo, hi = f["placed_rate_ci95"]
        lines.append(
            f"| {v} | {100 * u['value']:.1f} [{100 * u['lo']:.1f}, {100 * u['hi']:.1f}] % "
            f"| {f['actions']} | {f['placed']} | {100 * lo:.1f}-{100 * hi:.1f} % |"
        )
    lines += [
        "",
        "| variant | loop wall s (sum) | mean per episode [95 %] | calibration trials wall s |",
        "|---|---|---|---|",
    ]
    for v, row in out["loop_s"].items():
        ci = row["mean_ci95"]
        lines.append(
            f"| {v} | {row['sum']} | {ci['value']} [{ci['lo']}, {ci['hi']}] "
            f"| {out['trial_wall_s'][v]} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()

"""Replan each stored refusal of a physics store in an otherwise empty bin.

For every item-face a store's episodes refused before the box moved for a plan (outcome
collision, ik_failed or no_path), the same pick (the item's box alone in the same belt
slot, the arm at home) is planned to the same target with the bin empty but for its
kept-out corner blocks (``PickPlanner.plan``, no staging detour). A refusal that plans
there was caused by what stood in the bin (placed neighbours), one that fails there by
the target's place in the cell (walls, reach) or by the pick itself.

    python experiments/refusal_replan.py --store experiments/results/physics_runs_whole_r4 \\
        --rows step-measured-slot,reorient-space-contact --out experiments/results/refusal_replan

Writes ``<out>.json`` (one entry per refusal) and ``<out>.md``.
"""

from __future__ import annotations

import argparse
import json
from collections import Counter
from pathlib import Path

import mujoco

from step_sim import sim
from step_sim.bridge import empty_heightmap, place_target
from step_sim.control.executor import Executor
from step_sim.control.physics_cell import task_cell
from step_sim.sim.layout import layout_for

PLANNING = ("collision", "ik_failed", "no_path")
"""The refusal outcomes of a plan (the others are grips refused by the load rule)."""


def _cell(dims, surfaces, bin_name: str, task: str):
    env = sim.load(task, 0, specs=[sim.BoxSpec(0, tuple(dims), surfaces)],
                   layout=layout_for(bin_name))  # fmt: skip
    env.reset()
    cell = task_cell(env)
    return env, cell, Executor(cell)


def replan(refusal: dict, item: dict, bin_name: str, task: str) -> tuple[bool, str]:
    """(plans in the empty bin, why not) for one stored refusal."""
    env, cell, ex = _cell(item["dims"], item["surfaces"], bin_name, task)
    env.task.feed_slot(env.physics, refusal["slot"], 0, settled=True)
    mujoco.mj_forward(env.physics.model.ptr, env.physics.data.ptr)
    placement = {k: refusal[k] for k in ("face", "rotated")}
    placement |= {"position": refusal["cell"], "size": refusal["size"]}
    empty = empty_heightmap(env.task.layout)
    ex.planner.start(0)
    ex.planner.reset_failure()
    target = ex.planner.twin(0, place_target(env.task, placement, item["dims"], empty))
    plan = ex.planner.plan(0, refusal["face"], target, cell.arm_q())
    return plan is not None, "" if plan is not None else ex.plan_failure


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", type=Path, required=True)
    ap.add_argument("--rows", required=True, help="comma separated row folders")
    ap.add_argument("--task", default="pack_buffer3")
    ap.add_argument("--out", type=Path, default=Path("experiments/results/refusal_replan"))
    args = ap.parse_args()
    entries = []
    for row in args.rows.split(","):
        folder = args.store / row
        if not folder.is_dir():
            raise SystemExit(f"no row folder {folder}")
        meta = json.loads((folder / "meta.json").read_text())
        bin_name = meta.get("bin", "paper")
        for path in sorted(folder.glob("e*.json")):
            rec = json.loads(path.read_text())
            items = {it["id"]: it for it in rec["items"]}
            for r in rec["sim"]["rejected"]:
                if r["outcome"] not in PLANNING:
                    continue
                ok, why = replan(r, items[r["item"]], bin_name, args.task)
                entries.append({"row": row, "episode": path.stem, "item": r["item"],
                                "face": r["face"], "cell": r["cell"], "size": r["size"],
                                "slot": r["slot"], "outcome": r["outcome"],
                                "plans_in_empty_bin": ok, "empty_bin_failure": why})  # fmt: skip
                print(row, path.stem, r["face"], r["cell"], "plans" if ok else f"fails: {why}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.with_suffix(".json").write_text(json.dumps(entries, indent=1) + "\n")
    counts = Counter(
        (e["row"], "top" if e["face"] == "top" else "side", e["plans_in_empty_bin"])
        for e in entries
    )
    lines = [
        f"# Refusals replanned in an empty bin: {args.store}",
        "",
        f"`python experiments/refusal_replan.py --store {args.store} --rows {args.rows}`. "
        "Each refusal of a plan (collision, ik_failed, no_path) planned again with the "
        "item's box alone in its belt slot, the arm at home and the bin empty but for its "
        "kept-out blocks.",
        "",
        "| row | faces | refusals | plan in the empty bin | fail there too |",
        "|---|---|---|---|---|",
    ]
    for row in args.rows.split(","):
        for kind in ("top", "side"):
            ok, bad = counts[(row, kind, True)], counts[(row, kind, False)]
            if ok + bad:
                lines.append(f"| {row} | {kind} | {ok + bad} | {ok} | {bad} |")
    fails = Counter(
        e["empty_bin_failure"].split(" at ")[0] for e in entries if e["empty_bin_failure"]
    )
    if fails:
        lines += ["", "Why those that fail in the empty bin fail there:", ""]
        lines += [f"- {n} x {why}" for why, n in fails.most_common()]
    args.out.with_suffix(".md").write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}.md and .json")


if __name__ == "__main__":
    main()

"""Where the cell's MuJoCo time goes: the bench episode's physics steps by regime.

Plays the ``step-sim bench physics`` episode (pack_buffer3, reorient-space, seed 0,
the fast cell paths) and, for every physics step, reads the contact count, the
constraint rows, the awake trees and MuJoCo's own step timer. Steps are grouped by
regime: no contact (free moves, holds in the air), a few contacts (the belt, approaches,
set-downs), a held box (the cups' lip contacts: each of the six cylinder lips meets the
face in about four points), and the stacked bin awake (a set-down wakes the stack's
island, which stays awake until every box in it is still). Writes
``experiments/results/physics_step_profile.md`` and ``.json``.

    python experiments/physics_step_profile.py [--seed 0]
"""

from __future__ import annotations

import argparse
import json
import time

import mujoco
import numpy as np
from common import RESULTS

from step_sim.files import write_text

REGIMES = (
    ("no contact", 0, 1),
    ("1-19 contacts", 1, 20),
    ("20-39 contacts (a held box)", 20, 40),
    ("40-79 contacts", 40, 80),
    (">= 80 contacts (the stack awake)", 80, 10**9),
)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    from step_sim.bridge.closed_loop import run_closed_loop
    from step_sim.control.physics_cell import PhysicsCell
    from step_sim.episodes import EpisodeSpec

    rows = []
    timer_id = int(mujoco.mjtTimer.mjTIMER_STEP)
    orig = PhysicsCell._fused_step

    def fused_step(self):
        step = orig(self)
        if step is None:
            return None
        d = self.d

        def measured(q_ref, qd_ref):
            before = d.timer[timer_id].duration
            step(q_ref, qd_ref)
            rows.append((d.timer[timer_id].duration - before, d.ncon, d.nefc, d.ntree_awake))

        return measured

    PhysicsCell._fused_step = fused_step
    try:
        spec = EpisodeSpec(policy="reorient-space", task="pack_buffer3", seed=args.seed)
        t0 = time.perf_counter()
        res = run_closed_loop(spec.build())
        wall = time.perf_counter() - t0
    finally:
        PhysicsCell._fused_step = orig
    d = res.cell_env.physics.data.ptr
    total = float(d.timer[timer_id].duration)
    r = np.array(rows)
    out = {
        "seed": args.seed,
        "actions": len(res.record["sim"]["actions"]),
        "sim_s": res.record["sim"]["sim_s"],
        "wall_s": round(wall, 2),
        "mujoco_step_s": round(total, 2),
        "steps_profiled": len(rows),
        "nbody": int(res.cell_env.physics.model.nbody),
        "phases_s": {
            name.removeprefix("mjTIMER_").lower(): round(
                float(d.timer[int(getattr(mujoco.mjtTimer, name))].duration), 3
            )
            for name in dir(mujoco.mjtTimer)
            if name.startswith("mjTIMER_") and name != "mjTIMER_NTIMER"
        },  # fmt: skip
        "regimes": [],
    }
    for name, lo, hi in REGIMES:
        sel = (r[:, 1] >= lo) & (r[:, 1] < hi)
        if not sel.any():
            continue
        out["regimes"].append({
            "regime": name,
            "steps": int(sel.sum()),
            "mujoco_s": round(float(r[sel, 0].sum()), 3),
            "us_per_step": round(float(r[sel, 0].mean() * 1e6), 1),
            "constraint_rows": round(float(r[sel, 2].mean()), 1),
            "awake_trees": round(float(r[sel, 3].mean()), 1),
        })  # fmt: skip
    write_text(RESULTS / "physics_step_profile.json", json.dumps(out, indent=1) + "\n")
    lines = [
        "# Where the cell's MuJoCo time goes",
        "",
        f"The `step-sim bench physics` episode (seed {out['seed']}, {out['actions']} actions, "
        f"{out['sim_s']} simulated s, {out['nbody']} bodies), fast cell paths: "
        f"{out['mujoco_step_s']} s in MuJoCo's step of {out['wall_s']} s wall "
        f"(`python experiments/physics_step_profile.py`; {out['steps_profiled']} of the "
        "steps ran in the fused loop and are profiled here, the rest are servo settles).",
        "",
        "| regime | steps | MuJoCo s | us / step | constraint rows | awake trees |",
        "|---|---|---|---|---|---|",
    ]
    for g in out["regimes"]:
        lines.append(
            f"| {g['regime']} | {g['steps']} | {g['mujoco_s']} | {g['us_per_step']} "
            f"| {g['constraint_rows']} | {g['awake_trees']} |"
        )
    ph = out["phases_s"]
    lines += [
        "",
        "MuJoCo's phases over the whole episode (s): "
        + ", ".join(f"{k} {v}" for k, v in sorted(ph.items()) if v > 0),
    ]
    write_text(RESULTS / "physics_step_profile.md", "\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()

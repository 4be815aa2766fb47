"""Grid fronts in measured seconds (issue #11): STEP trained on the measured table against
STEP trained on the paper's assigned units, both planning and scored with the measured
table, beside the heuristics in seconds, at k = 1 / 3 / 5.

Every row is evaluated with the ``table`` cost model of ``--table`` (seconds per action
from calibration), on the same seeded item streams. Per STEP checkpoint: a sweep over
``common.HV_PREFERENCES``, its non-dominated points and hypervolume with the reference
point util 0.70 and ``--ref-time`` seconds (fixed, so rows compare); per heuristic (k
items, the measured table's costs): mean utilization and seconds with 95 % intervals.

    python experiments/measured_fronts.py --episodes 100 \
        --measured assets/checkpoints/step_measured_k5.pt
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from common import CHECKPOINTS, HV_PREFERENCES, markdown_table, parser, run_policy, run_step_prefs
from common import write as write_md

from step_sim.files import save_figure, write_json
from step_sim.packing.preference import DEFAULT_PREFERENCE
from step_sim.stats import bootstrap_mean

TABLE = "assets/costs/measured.json"
HEURISTICS = ("top-face-space", "reorient-space", "reorient-time")
REF_UTIL = 0.70


def front(util: np.ndarray, time: np.ndarray) -> np.ndarray:
    """Mask of the non-dominated points (util up, time down)."""
    keep = np.ones(len(util), bool)
    for i in range(len(util)):
        dom = (util >= util[i]) & (time <= time[i]) & ((util > util[i]) | (time < time[i]))
        keep[i] = not dom.any()
    return keep


def hv(util: np.ndarray, time: np.ndarray, ref_time: float) -> float:
    """Area dominated by the points above util REF_UTIL and below ``ref_time``."""
    from step_sim.rl.pareto import hypervolume

    return float(hypervolume(util, time, REF_UTIL, ref_time))


def sweep(checkpoint: Path, k: int, episodes: int, seed: int) -> list[dict]:
    from step_sim.packing.metrics import summarize

    prefs = [(w, 1.0 - w) for w in HV_PREFERENCES]
    recs = run_step_prefs(checkpoint, k, prefs, episodes, seed, cost_model=f"table:{TABLE}")
    return [summarize(r) | {"w_space": w} for r, (w, _) in zip(recs, prefs, strict=True)]


def main() -> None:
    p = parser(__doc__, episodes=100)
    p.add_argument("--measured", type=Path, default=CHECKPOINTS / "step_measured_k5.pt")
    p.add_argument("--assigned", type=Path, default=CHECKPOINTS / "step_k5.pt")
    p.add_argument("--buffers", default="1,3,5")
    p.add_argument("--ref-time", type=float, default=700.0, help="HV reference (s)")
    args = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, out = [], {}
    fig, axes = plt.subplots(1, 3, figsize=(13, 4), sharey=True)
    for ax, k in zip(axes, [int(b) for b in args.buffers.split(",")], strict=False):
        for name, ckpt in (("STEP-measured", args.measured), ("STEP-assigned", args.assigned)):
            pts = sweep(ckpt, k, args.episodes, args.seed)
            u = np.array([s["util_mean"] for s in pts]) / 100
            t = np.array([s["time_mean"] for s in pts])
            f = front(u, t)
            h = hv(u, t, args.ref_time)
            order = np.argsort(t[f])
            ax.plot(t[f][order], 100 * u[f][order], "-o", ms=3, label=f"{name} (HV {h:.2f})")
            best = max(pts, key=lambda s: s["util_mean"])
            rows.append([f"{name}-{k}", f"{h:.3f}", f"{best['util_mean']:.2f}",
                         f"{best['time_mean']:.1f}", int(f.sum())])  # fmt: skip
            out[f"{name}-{k}"] = {"hypervolume": h, "points": pts, "checkpoint": str(ckpt)}
        for name in HEURISTICS:
            # the env offers the policy's own faces
            recs = run_policy(name, k, DEFAULT_PREFERENCE, args.episodes, args.seed,
                              cost_model=f"table:{TABLE}", faces=None)  # fmt: skip
            util = bootstrap_mean([100 * r["utilization"] for r in recs], args.seed)
            secs = bootstrap_mean([r["total_time"] for r in recs], args.seed)
            ax.plot([secs.value], [util.value], "x", ms=8, label=name)
            rows.append([f"{name}-{k}", "-", f"{util.value:.2f} [{util.lo:.2f}, {util.hi:.2f}]",
                         f"{secs.value:.1f} [{secs.lo:.1f}, {secs.hi:.1f}]", "-"])  # fmt: skip
            out[f"{name}-{k}"] = {"util": util.to_json(2), "seconds": secs.to_json(1)}
        ax.set_title(f"k = {k}")
        ax.set_xlabel("episode time (measured s)")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("space utilization (%)")
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, args.out / "measured_fronts.png", dpi=120)
    write_json(args.out / "measured_fronts.json", out)
    text = (
        f"# Grid fronts in measured seconds ({args.episodes} episodes per point, seed "
        f"{args.seed}, table `{TABLE}`)\n\nSTEP rows: sweep over w_space in "
        f"{list(HV_PREFERENCES)}; HV reference util {REF_UTIL}, time {args.ref_time:g} s; "
        "'best util' is the sweep's highest-utilization point. Heuristic rows: mean [95 % "
        "bootstrap interval].\n\n"
        + markdown_table(["row", "HV", "util % (best / mean)", "seconds", "front points"], rows)
        + "\n![fronts](measured_fronts.png)\n"
    )
    write_md(args.out, "measured_fronts.md", text)


if __name__ == "__main__":
    main()

"""Pareto fronts of STEP at buffer sizes 1, 3, 5 (paper figure "Pareto front"), with
hypervolumes (reference util 0.70, time 70) and a check against the paper's STEP-k rows.

Episodes end by ``--end-rule`` (default ``head-fits-nowhere``, the rule whose episode ends
match the paper's, ``results/end_rule.md``; ``none-fits`` is selectable).

``--placement cem`` sweeps the same network on the CEM-learned placement; its files get
the suffix ``_cem`` (``pareto_fronts_cem.md``, ``pareto_cem_k*/``), ``head-fits-nowhere``
adds ``_head`` and ``--seed`` other than 0 ``_s<seed>`` (``pareto_cem_head_s2_k3/``), so the
fronts made under ``none-fits`` (no rule suffix) stay as they are."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    PAPER_STEP,
    SWEEP_EXTRA_W,
    add_end_rule,
    dominating_row,
    markdown_table,
    normal_interval,
    parser,
    read_sweep_rows,
    rule_note,
    sweep_checkpoint,
    sweep_end_rule,
    sweep_suffix,
    write,
)

from step_sim.files import save_figure


def main() -> None:
    p = parser(__doc__, episodes=100)
    p.add_argument("--points", type=int, default=21)
    p.add_argument("--checkpoint", default=str(CHECKPOINTS / "step_k5.pt"))
    p.add_argument("--buffers", default="1,3,5")
    p.add_argument("--placement", default=None,
                   help="placement module (default: the checkpoint's own, contact)")  # fmt: skip
    p.add_argument("--extra-w", default=",".join(map(str, SWEEP_EXTRA_W)),
                   help="w_space values added to the uniform sweep, where the front bends")  # fmt: skip
    p.add_argument("--reuse", action="store_true",
                   help="keep a buffer's sweep already in --out when it was made with the same "
                        "episodes, seed, placement, end rule, preferences and a byte-identical "
                        "checkpoint")  # fmt: skip
    add_end_rule(p)
    args = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    suffix = sweep_suffix(args.placement, args.seed, args.end_rule)
    rows, fig = [], plt.figure(figsize=(6, 4.5))
    ax = fig.gca()
    for k in [int(b) for b in args.buffers.split(",")]:
        out = args.out / f"pareto{suffix}_k{k}"
        extra = tuple(float(w) for w in args.extra_w.split(",") if w)
        res = _reusable(args, out, k, extra) if args.reuse else None
        if res is None:
            res = sweep_checkpoint(args.checkpoint, k, args.episodes, out, seed=args.seed,
                                   placement=args.placement, points=args.points, extra=extra,
                                   end_rule=args.end_rule)  # fmt: skip
        pts = read_sweep_rows(out)
        u = np.array([float(r["util_mean"]) for r in pts])
        t = np.array([float(r["time_mean"]) for r in pts])
        front = np.array([r["pareto"] == "1" for r in pts])
        line = ax.plot(t[front][np.argsort(t[front])], u[front][np.argsort(t[front])], "-o", ms=3,
                       label=f"STEP-{k} (HV {res['hypervolume']:.3f})")[0]  # fmt: skip
        pu, pt = PAPER_STEP.get(k, (None, None))
        if pu is not None:
            ax.plot([pt], [pu], "x", ms=9, color=line.get_color())
            best = _dominating(pts, pu, pt)
            dom = best != "-"
        else:
            dom, best = "-", "-"
        i95 = int(np.argmin(np.abs(np.array([float(r["w_space"]) for r in pts]) - 0.95)))
        rows.append([f"STEP-{k}", _hv_text(res), f"{u[i95]:.2f}", f"{t[i95]:.2f}",
                     f"{pu} / {pt}" if pu else "-", dom, best, int(front.sum())])  # fmt: skip
    ax.set_xlabel("operational time (assigned cost units)")
    ax.set_ylabel("space utilization (%)")
    ax.set_title("STEP Pareto fronts (x = paper STEP-k at w=(0.95,0.05))")
    ax.legend(fontsize=8)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, args.out / f"pareto_fronts{suffix}.png", dpi=130)
    text = (
        f"# Pareto fronts ({args.points} preferences, {args.episodes} episodes each, seed {args.seed}, "
        f"placement {args.placement or 'contact (the checkpoint s own)'}"
        f"{rule_note(args.end_rule, f', end rule {args.end_rule}')})\n\n"
        "Hypervolume: reference point util 0.70 (fraction), time 70; util maximized, time minimized;\n"
        "in brackets its 95 % bootstrap interval (episodes resampled jointly across preferences).\n"
        "'w=0.95 row' is the sweep point nearest w = (0.95, 0.05). 'dominates paper' = some point of\n"
        "the sweep has util >= and time <= the paper's STEP-k row; 'dominating point' is the one\n"
        "of those with the largest util margin, with 95 % normal intervals over the episodes.\n\n"
        + markdown_table(
            [
                "policy",
                "hypervolume",
                "util @w=.95",
                "time @w=.95",
                "paper util / time",
                "dominates paper",
                "dominating point (w_space: util, time)",
                "front points",
            ],
            rows,
        )  # fmt: skip
        + f"\n![fronts](pareto_fronts{suffix}.png)\n"
    )
    write(args.out, f"pareto_fronts{suffix}.md", text)


def _hv_text(res: dict) -> str:
    hv = f"{res['hypervolume']:.4f}"
    if "hypervolume_low" in res:
        hv += f" [{res['hypervolume_low']:.2f}, {res['hypervolume_high']:.2f}]"
    return hv


def _reusable(args, out, k: int, extra) -> dict | None:
    """The sweep in ``out`` if it answers this call (same buffer, episodes, seed, placement,
    end rule, preferences, and a checkpoint with the same bytes, compared by SHA-256) and kept its
    episodes (the hypervolume's interval), else None."""
    import hashlib
    import json
    from pathlib import Path

    from step_sim.rl.pareto import sweep_preferences

    try:
        res = json.loads((out / "hypervolume.json").read_text())
        made_with = Path(res["checkpoint"])
        if not made_with.is_absolute():  # relative to where that sweep ran: experiments/
            made_with = Path(__file__).parent / made_with
        same = (res["buffer"], res["episodes"], res["seed"], res["points"]) == (
            k,
            args.episodes,
            args.seed,
            len(sweep_preferences(args.points, extra)),
        ) and res["placement"] == (args.placement or res["placement"])
        same = same and sweep_end_rule(res) == args.end_rule
        same = same and "hypervolume_low" in res  # older sweeps kept no episodes: sweep again
        digest = [hashlib.sha256(Path(c).read_bytes()).hexdigest()
                  for c in (made_with, args.checkpoint)]  # fmt: skip
    except (OSError, KeyError, ValueError):
        return None
    if not (same and digest[0] == digest[1]):
        return None
    print(f"reusing {out} (made with {res['checkpoint']}, the same bytes)")
    from step_sim.files import write_json

    res = {**res, "checkpoint": str(args.checkpoint), "checkpoint_sha256": digest[1],
           "swept_as": res.get("swept_as", res["checkpoint"])}  # fmt: skip
    write_json(out / "hypervolume.json", res)
    return res


def _dominating(points: list[dict], paper_util: float, paper_time: float) -> str:
    """The sweep point dominating the paper's row with the largest util margin, with 95 %
    normal intervals over the episodes; '-' if none."""
    r = dominating_row(points, paper_util, paper_time)
    if r is None:
        return "-"
    n = int(r["episodes"])
    util = normal_interval(float(r["util_mean"]), float(r["util_std"]), n)
    time = normal_interval(float(r["time_mean"]), float(r["time_std"]), n)
    return f"{float(r['w_space']):g}: {util}, {time}"


if __name__ == "__main__":
    main()

"""Learning curves of the training runs (rolling training-episode utilization / time and
the BC / PPO losses vs wall-clock), from the CSV logs copied to experiments/results/logs."""

from __future__ import annotations

import csv

from common import RESULTS, markdown_table, parser, write

from step_sim.files import save_figure


def _f(x: str) -> float:
    try:
        return float(x)
    except ValueError:
        return float("nan")


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--logs", default=str(RESULTS / "logs"))
    args = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    from pathlib import Path

    import matplotlib.pyplot as plt

    logs = sorted(p for p in Path(args.logs).glob("*.csv") if not p.stem.endswith("_eval"))
    evals = sorted(Path(args.logs).glob("*_eval.csv"))
    fig, axes = plt.subplots(1, 4 if evals else 3, figsize=(18 if evals else 14, 4))
    rows = []
    for path in logs:
        r = list(csv.DictReader(path.open()))
        if not r:
            continue
        t = [_f(x["wall_s"]) / 60 for x in r]
        axes[0].plot(t, [100 * _f(x["util_hi_w"]) for x in r], label=path.stem)
        axes[1].plot(t, [_f(x["time_hi_w"]) for x in r], label=path.stem)
        axes[2].plot(t, [_f(x["loss_a"]) for x in r], label=path.stem)
        bc = [x for x in r if x["phase"] == "bc"]
        ppo = [x for x in r if x["phase"] == "ppo"]
        last = r[-1]
        rows.append([path.stem, len(bc), len(ppo), last["env_steps"], f"{_f(last['wall_s']) / 60:.1f}",
                     f"{_f(last['env_steps']) / max(_f(last['wall_s']), 1e-9):.1f}",
                     f"{100 * _f(last['util_hi_w']):.2f}", f"{_f(last['time_hi_w']):.2f}"])  # fmt: skip
    axes[0].set(xlabel="wall-clock (min)", ylabel="util % (last 100 train episodes, w_space>=0.8)")
    axes[1].set(xlabel="wall-clock (min)", ylabel="time (same episodes)")
    axes[2].set(xlabel="wall-clock (min)", ylabel="BC loss / PPO policy loss")
    axes[0].legend(fontsize=7)
    eval_rows = []
    for path in evals:  # greedy evaluation of kept snapshots (experiments/eval_curve.py)
        r = list(csv.DictReader(path.open()))
        ks = sorted(int(c[6:]) for c in r[0] if c.startswith("util_k"))
        for k in ks:
            axes[3].plot([int(x["update"]) for x in r], [_f(x[f"util_k{k}"]) for x in r], "-o",
                         ms=3, label=f"{path.stem[:-5]} k={k}")  # fmt: skip
        for x in r:
            eval_rows.append([path.stem[:-5], x["update"], x["env_steps"], f"{_f(x['wall_s']) / 60:.1f}",
                              *[f"{x[f'util_k{k}']} / {x[f'time_k{k}']}" for k in ks]])  # fmt: skip
    if evals:
        axes[3].set(xlabel="update", ylabel="greedy util % (held-out episodes, w = (0.95, 0.05))")
        axes[3].legend(fontsize=7)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, args.out / "learning_curves.png", dpi=120)
    text = (
        "# Learning curves\n\nTraining-episode statistics are rolling over the last 100 finished\n"
        "episodes with w_space >= 0.8 (behaviour policy: sampled actions, DAgger mix in BC).\n"
        "Wall-clock is training time on the shared 2-core machine (other jobs running).\n\n"
        + markdown_table(
            [
                "run",
                "BC updates",
                "PPO updates",
                "env steps",
                "wall min",
                "env steps/s",
                "util % (train)",
                "time (train)",
            ],
            rows,
        )  # fmt: skip
        + (
            "\n## Greedy evaluation of kept snapshots\n\n"
            "`experiments/eval_curve.py --run runs/<run> --seed 1` (held-out item streams, "
            "w = (0.95, 0.05)); util % / time per buffer size.\n\n"
            + markdown_table(["run", "update", "env steps", "wall min", "k=1", "k=5"], eval_rows)
            if eval_rows
            else ""
        )
        + "\n![curves](learning_curves.png)\n"
    )
    write(args.out, "learning_curves.md", text)


if __name__ == "__main__":
    main()

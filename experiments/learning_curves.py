"""Learning curves of the training runs (rolling training-episode utilization / time and
the BC / PPO losses vs wall-clock), from the CSV logs copied to experiments/results/logs."""

from __future__ import annotations

import csv

from common import RESULTS, markdown_table, parser, write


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

    logs = sorted(Path(args.logs).glob("*.csv"))
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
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
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out / "learning_curves.png", dpi=120)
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
        + "\n![curves](learning_curves.png)\n"
    )
    write(args.out, "learning_curves.md", text)


if __name__ == "__main__":
    main()

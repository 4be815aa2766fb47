"""Recipe ablation: paper-sized network vs the CPU config, with and without the BC warm
start (and BC alone vs BC + MOPPO), at k = 5, w = (0.95, 0.05), with each run's cost."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    W_PAPER,
    markdown_table,
    parser,
    row_values,
    run_step,
    summary,
    write,
)

RUNS = [  # label, checkpoint under assets/checkpoints
    ("STEP cpu config, BC only", "ablation/step_cpu_bc.pt"),
    (
        "STEP cpu config, BC + MOPPO (session 1, heuristic placement)",
        "ablation/step_cpu_heuristic.pt",
    ),
    ("STEP cpu config, MOPPO only (no warm start)", "ablation/step_cpu_ppo_only.pt"),
    ("paper config (d128/3 blocks/80 EMS), BC", "ablation/paper_bc.pt"),
    ("paper config, MOPPO only", "ablation/paper_ppo_only.pt"),
]


def main() -> None:
    args = parser(__doc__, episodes=100).parse_args()
    import torch

    rows = []
    for label, rel in RUNS:
        path = CHECKPOINTS / rel
        if not path.exists():
            rows.append([label, "not trained", "-", "-", "-", "-", "-", "-", "-"])
            continue
        c = torch.load(path, map_location="cpu", weights_only=False)["counters"]
        s = summary(run_step(path, 5, W_PAPER, args.episodes, args.seed))
        rows.append([label, *row_values(s), c["update"], c["env_steps"], f"{c['wall'] / 3600:.2f}"])
    text = (
        f"# Recipe ablation, k = 5, w = (0.95, 0.05), {args.episodes} episodes, seed {args.seed}\n\n"
        '"train wall h" = wall-clock hours of the training process on the shared 2-core machine\n'
        "(2 env worker processes + the learner; other engineers' jobs ran concurrently).\n\n"
        + markdown_table(
            ["Run", "Uti", "Var", "Num", "Time", "VarTime", "updates", "env steps", "train wall h"],
            rows,
        )  # fmt: skip
    )
    write(args.out, "ablation.md", text)


if __name__ == "__main__":
    main()

"""Recipe ablation: paper-sized network vs the CPU config, with and without the BC warm
start (and BC alone vs BC + MOPPO), at k = 5, w = (0.95, 0.05), with each run's cost."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    HV_PREFERENCES,
    W_PAPER,
    hypervolume_of,
    markdown_table,
    parser,
    row_values,
    run_step,
    summary,
    write,
)

RUNS = [  # label, checkpoint under assets/checkpoints (each evaluated on its trained placement)
    ("cpu config, BC only", "ablation/step_cpu_bc.pt"),
    ("cpu config, BC + MOPPO (session 1)", "ablation/step_cpu_heuristic.pt"),
    ("cpu config, MOPPO only (no warm start)", "ablation/step_cpu_ppo_only.pt"),
    ("cpu config, + DAgger from the contact teacher (step-contact)", "ablation/step_contact_bc.pt"),
    (
        "step-contact + DAgger from the lookahead search (step-lookahead)",
        "ablation/step_lookahead_dagger.pt",
    ),
    ("step-contact + lookahead DAgger + face features (step-features, shipped)", "step_k5.pt"),
    ("cpu config, step-contact + MOPPO (600 updates, lr 1e-4)", "ablation/step_contact_moppo.pt"),
    ("paper config (d128/3 blocks/80 EMS), DAgger from scratch", "ablation/paper_contact_bc.pt"),
    ("paper config, MOPPO only", "ablation/paper_ppo_only.pt"),
]


def main() -> None:
    p = parser(__doc__, episodes=100)
    p.add_argument("--hv-episodes", type=int, default=100,
                   help="episodes per preference of the k = 5 hypervolume column")  # fmt: skip
    args = p.parse_args()
    from step_sim.rl.checkpoint import load_checkpoint

    rows = []
    for label, rel in RUNS:
        path = CHECKPOINTS / rel
        if not path.exists():
            rows.append([label, "-", "not trained", "-", "-", "-", "-", "-", "-", "-", "-"])
            continue
        data = load_checkpoint(path)
        c, placement = data["counters"], data["config"].get("placement", "heuristic")
        s = summary(run_step(path, 5, W_PAPER, args.episodes, args.seed))
        hv = hypervolume_of(path, 5, args.hv_episodes, args.seed)
        rows.append([label, placement, *row_values(s), f"{hv:.3f}", c["update"], c["env_steps"],
                     f"{c['wall'] / 3600:.2f}"])  # fmt: skip
    text = (
        f"# Recipe ablation, k = 5, w = (0.95, 0.05), {args.episodes} episodes, seed {args.seed}\n\n"
        '"train wall h" = wall-clock hours of the training process on the shared 2-core machine\n'
        "(env worker processes + the learner; other jobs ran concurrently). A run started from\n"
        "another's weights counts only its own updates: the shipped weights come from session 1\n"
        "(BC + MOPPO), then step-contact, then step-features, so their cost is the sum of\n"
        "those three rows.\n"
        f'"HV k=5": hypervolume (util 0.70, time 70) of the greedy sweep over w_space in\n'
        f"{', '.join(map(str, HV_PREFERENCES))}, {args.hv_episodes} episodes each. The single\n"
        "w = 0.95 point means different things for students of different teachers: those of\n"
        "the lookahead search trade more time for space at the same w.\n\n"
        + markdown_table(
            [
                "Run",
                "Placement",
                "Uti",
                "Var",
                "Num",
                "Time",
                "VarTime",
                "HV k=5",
                "updates",
                "env steps",
                "train wall h",
            ],  # fmt: skip
            rows,
        )  # fmt: skip
    )
    write(args.out, "ablation.md", text)


if __name__ == "__main__":
    main()

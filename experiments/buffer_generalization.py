"""Buffer-size generalization of STEP (trained on k = 5) at w = (0.95, 0.05), k = 1..10,
beside the paper's STEP-1/3/5 rows."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    W_PAPER,
    markdown_table,
    parser,
    row_values,
    run_step,
    shown,
    summary,
    write,
)

PAPER = {
    1: ["81.76", "6.16", "31.55", "53.84", "12.46"],
    3: ["87.45", "3.82", "34.10", "54.89", "12.01"],
    5: ["89.72", "3.21", "34.96", "53.89", "11.68"],
}


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--checkpoint", default=str(CHECKPOINTS / "step_k5.pt"))
    p.add_argument("--buffers", default="1,3,5,7,10")
    args = p.parse_args()
    rows = []
    for k in [int(b) for b in args.buffers.split(",")]:
        s = summary(run_step(args.checkpoint, k, W_PAPER, args.episodes, args.seed))
        rows.append([f"STEP-{k} (ours)", *row_values(s)])
        if k in PAPER:
            rows.append([f"STEP-{k} (paper)", *PAPER[k]])
    text = (
        f"# Buffer generalization, w = (0.95, 0.05), {args.episodes} episodes, seed {args.seed}\n\n"
        f"Checkpoint `{shown(args.checkpoint)}` (trained with k = 5 only).\n\n"
        + markdown_table(["Method", "Uti", "Var", "Num", "Time", "VarTime"], rows)
    )
    write(args.out, "buffer_generalization.md", text)


if __name__ == "__main__":
    main()

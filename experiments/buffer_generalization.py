"""Buffer-size generalization of STEP (trained on k = 5) at w = (0.95, 0.05), k = 1..10,
beside the paper's STEP-1/3/5 rows.

Episodes end by ``--end-rule`` (default ``head-fits-nowhere``, the rule whose episode ends
match the paper's, ``results/end_rule.md``; ``none-fits`` is selectable). Writes
``buffer_generalization.md`` under ``none-fits``, ``buffer_generalization_head.md`` under
``head-fits-nowhere``.

    .venv/bin/python experiments/buffer_generalization.py [--episodes 100] [--end-rule R]
"""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    W_PAPER,
    add_end_rule,
    markdown_table,
    parser,
    row_values,
    rule_note,
    rule_suffix,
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
    add_end_rule(p)
    args = p.parse_args()
    rule = args.end_rule
    rows = []
    for k in [int(b) for b in args.buffers.split(",")]:
        s = summary(run_step(args.checkpoint, k, W_PAPER, args.episodes, args.seed, end_rule=rule))
        rows.append([f"STEP-{k} (ours)", *row_values(s)])
        if k in PAPER:
            rows.append([f"STEP-{k} (paper)", *PAPER[k]])
    text = (
        f"# Buffer generalization, w = (0.95, 0.05), {args.episodes} episodes, seed {args.seed}"
        f"{rule_note(rule, f', end rule {rule}')}\n\n"
        f"Checkpoint `{shown(args.checkpoint)}` (trained with k = 5 only).\n\n"
        + markdown_table(["Method", "Uti", "Var", "Num", "Time", "VarTime"], rows)
    )
    write(args.out, f"buffer_generalization{rule_suffix(rule)}.md", text)


if __name__ == "__main__":
    main()

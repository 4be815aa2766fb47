"""Main comparison table (paper Table "Comparison of bin packing performance"):
TopFaceSpace, ReorientSpace-1, ReorientTime-1 and STEP-1, with the face mix.

Episodes end by ``--end-rule`` (default ``head-fits-nowhere``, the rule whose episode ends
match the paper's, ``results/end_rule.md``; at k = 1 it ends every episode where
``none-fits`` does, the buffer's one item being its head). Writes ``main_table.md`` under
``none-fits``, ``main_table_head.md`` under ``head-fits-nowhere``.

    .venv/bin/python experiments/main_table.py [--episodes 100] [--seed 0] [--end-rule R]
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
    run_policy,
    run_step,
    summary,
    write,
)  # fmt: skip

PAPER = {
    "TopFaceSpace": ["75.59", "7.25", "28.95", "57.87", "14.31", "100.00", "0.00", "0.00", "0.00"],
    "ReorientSpace-1": ["84.05", "5.64", "32.26", "96.60", "20.01", "32.87", "34.45", "32.67", "0"],
    "ReorientTime-1": [
        "75.98",
        "6.97",
        "29.07",
        "36.08",
        "9.30",
        "59.07",
        "27.04",
        "12.16",
        "1.73",
    ],
    "STEP-1": ["81.76", "6.16", "31.55", "53.84", "12.46", "49.79", "26.50", "20.77", "2.92"],
}
# (label, learned checkpoint, registry fallback, faces, preference)
ROWS = [
    ("TopFaceSpace", "top_face_space.pt", "top-face-space", ("top",), (1.0, 0.0)),
    (
        "ReorientSpace-1",
        "reorient_space.pt",
        "reorient-space",
        ("top", "front", "left"),
        (1.0, 0.0),
    ),
    ("ReorientTime-1", "reorient_time.pt", "reorient-time", ("top", "front", "left"), (0.0, 1.0)),
    ("STEP-1", "step_k5.pt", None, None, W_PAPER),
]


def face_mix(s: dict) -> list[str]:
    return [f"{s[k]:.2f}" for k in ("top_pct", "front_pct", "left_right_pct", "back_pct")]


def main() -> None:
    p = parser(__doc__)
    add_end_rule(p)
    args = p.parse_args()
    rule = args.end_rule
    rows = []
    for label, ckpt, fallback, faces, w in ROWS:
        path = CHECKPOINTS / ckpt
        if path.exists():
            recs = run_step(path, 1, w, args.episodes, args.seed, end_rule=rule)
            source = f"learned `{ckpt}`"
        else:
            recs = run_policy(fallback, 1, w, args.episodes, args.seed, faces=faces,
                              end_rule=rule)  # fmt: skip
            source = f"heuristic `{fallback}` (no checkpoint)"
        s = summary(recs)
        rows.append([f"{label} (ours: {source})", *row_values(s), *face_mix(s)])
        # the paper's rows stand on a learned placement: ours is the CEM-learned one
        if fallback is not None:
            recs = run_policy(fallback, 1, w, args.episodes, args.seed, faces=faces,
                              placement="cem", end_rule=rule)  # fmt: skip
            src = f"rule `{fallback}` on the CEM-learned placement"
        else:
            recs, src = (
                run_step(path, 1, w, args.episodes, args.seed, placement="cem", end_rule=rule),
                (f"learned `{ckpt}` on the CEM-learned placement"),
            )
        s = summary(recs)
        rows.append([f"{label} (ours: {src})", *row_values(s), *face_mix(s)])
        rows.append([f"{label} (paper)", *PAPER[label]])
    text = (
        f"# Main comparison, buffer 1, {args.episodes} episodes, seed {args.seed}"
        f"{rule_note(rule, f', end rule {rule}')}\n\n"
        "STEP-1 is the k = 5 checkpoint evaluated with one item at w = (0.95, 0.05). "
        "'on the CEM-learned placement': the registry rule (the row's faces) or the network on "
        "the `cem` placement module, whose weights the cross-entropy method learned "
        "(`assets/checkpoints/placement_cem.json`; intervals in `k1_targets.md`)."
        + rule_note(
            rule,
            f" Episodes end by `{rule}`, the rule whose episode ends match the "
            "paper's (`end_rule.md`); at k = 1 it ends every episode where `none-fits` "
            "does, the buffer's one item being its head; intervals under it in "
            "`k1_targets_head.md`.",
        )
        + "\n\n"
        + markdown_table(
            [
                "Method",
                "Uti",
                "Var",
                "Num",
                "Time",
                "VarTime",
                "Top %",
                "Front %",
                "Left+Right %",
                "Back %",
            ],
            rows,
        )  # fmt: skip
    )
    write(args.out, f"main_table{rule_suffix(rule)}.md", text)


if __name__ == "__main__":
    main()

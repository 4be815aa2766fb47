"""Main comparison table (paper Table "Comparison of bin packing performance"):
TopFaceSpace, ReorientSpace-1, ReorientTime-1 and STEP-1, with the face mix."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    W_PAPER,
    markdown_table,
    parser,
    row_values,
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
    args = parser(__doc__).parse_args()
    rows = []
    for label, ckpt, fallback, faces, w in ROWS:
        path = CHECKPOINTS / ckpt
        if path.exists():
            recs, source = run_step(path, 1, w, args.episodes, args.seed), f"learned `{ckpt}`"
        else:
            recs = run_policy(fallback, 1, w, args.episodes, args.seed, faces=faces)
            source = f"heuristic `{fallback}` (no checkpoint)"
        s = summary(recs)
        rows.append([f"{label} (ours: {source})", *row_values(s), *face_mix(s)])
        # the paper's rows stand on a learned placement: ours is the CEM-learned one
        if fallback is not None:
            recs = run_policy(fallback, 1, w, args.episodes, args.seed, faces=faces,
                              placement="cem")  # fmt: skip
            src = f"rule `{fallback}` on the CEM-learned placement"
        else:
            recs, src = (
                run_step(path, 1, w, args.episodes, args.seed, placement="cem"),
                (f"learned `{ckpt}` on the CEM-learned placement"),
            )
        s = summary(recs)
        rows.append([f"{label} (ours: {src})", *row_values(s), *face_mix(s)])
        rows.append([f"{label} (paper)", *PAPER[label]])
    text = (
        f"# Main comparison, buffer 1, {args.episodes} episodes, seed {args.seed}\n\n"
        "STEP-1 is the k = 5 checkpoint evaluated with one item at w = (0.95, 0.05). "
        "'on the CEM-learned placement': the registry rule (the row's faces) or the network on "
        "the `cem` placement module, whose weights the cross-entropy method learned "
        "(`assets/checkpoints/placement_cem.json`; intervals in `k1_targets.md`).\n\n"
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
    write(args.out, "main_table.md", text)


if __name__ == "__main__":
    main()

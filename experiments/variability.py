"""Item-variability sweep (paper figure "Effect of variability in items"): util and time vs
the share of variable-shaped items (0..100 %, dims 1..6) for TopFaceSpace, ReorientSpace-1,
ReorientTime-1 and STEP-1/3/5."""

from __future__ import annotations

from common import (
    CHECKPOINTS,
    W_PAPER,
    markdown_table,
    parser,
    run_policy,
    run_step,
    summary,
    write,
)

from step_sim.files import save_figure

PRINCIPAL = ("top", "front", "left")
POLICIES = [  # label, checkpoint, fallback, faces, buffer, w
    ("TopFaceSpace", "top_face_space.pt", "top-face-space", ("top",), 1, (1.0, 0.0)),
    ("ReorientSpace-1", "reorient_space.pt", "reorient-space", PRINCIPAL, 1, (1.0, 0.0)),
    ("ReorientTime-1", "reorient_time.pt", "reorient-time", PRINCIPAL, 1, (0.0, 1.0)),
    ("STEP-1", "step_k5.pt", None, None, 1, W_PAPER),
    ("STEP-3", "step_k5.pt", None, None, 3, W_PAPER),
    ("STEP-5", "step_k5.pt", None, None, 5, W_PAPER),
]


def main() -> None:
    p = parser(__doc__, episodes=50)
    p.add_argument("--shares", default="0,0.25,0.5,0.75,1.0")
    args = p.parse_args()
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shares = [float(s) for s in args.shares.split(",")]
    results: dict[str, list[tuple[float, float]]] = {}
    for label, ckpt, fallback, faces, k, w in POLICIES:
        env = {"variable_share": None}
        path = CHECKPOINTS / ckpt
        for share in shares:
            env["variable_share"] = share
            if path.exists():
                recs = run_step(path, k, w, args.episodes, args.seed, **env)
            else:
                recs = run_policy(fallback, k, w, args.episodes, args.seed, faces=faces, **env)
            s = summary(recs)
            results.setdefault(label, []).append((s["util_mean"], s["time_mean"]))
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for label, vals in results.items():
        a1.plot([100 * s for s in shares], [v[0] for v in vals], "-o", ms=3, label=label)
        a2.plot([100 * s for s in shares], [v[1] for v in vals], "-o", ms=3, label=label)
    a1.set(xlabel="variable-shaped items (%)", ylabel="space utilization (%)")
    a2.set(xlabel="variable-shaped items (%)", ylabel="operational time")
    a1.legend(fontsize=7)
    fig.tight_layout()
    args.out.mkdir(parents=True, exist_ok=True)
    save_figure(fig, args.out / "variability_step.png", dpi=130)
    header = ["Policy"] + [f"{int(100 * s)} % util / time" for s in shares]
    rows = [[lab] + [f"{u:.2f} / {t:.2f}" for u, t in vals] for lab, vals in results.items()]
    srcs = ", ".join(f"{lab}: {'learned' if (CHECKPOINTS / c).exists() else 'heuristic ' + str(f)}"
                     for lab, c, f, *_ in POLICIES)  # fmt: skip
    text = (
        f"# Item variability, dims 1..6, {args.episodes} episodes per point, seed {args.seed}\n\n"
        f"Sources: {srcs}. The paper gives this only as a figure (no numbers to copy): the\n"
        "qualitative claims are TopFaceSpace's utilization drops as variability rises while\n"
        "ReorientSpace-1 and STEP stay stable, and STEP-3/5 have the highest utilization.\n\n"
        + markdown_table(header, rows)
        + "\n![variability](variability_step.png)\n"
    )
    write(args.out, "variability_step.md", text)


if __name__ == "__main__":
    main()

"""MCTS / GOPT-variant table (paper "Comparison of space and time performance across MCTS,
GOPT variants, ReorientSpace, and STEP-5").

Episodes end by ``--end-rule`` (default ``head-fits-nowhere``, the rule whose episode ends
match the paper's, ``results/end_rule.md``; ``none-fits`` is selectable). Writes
``mcts_gopt_table.md`` under ``none-fits``, ``mcts_gopt_table_head.md`` under
``head-fits-nowhere``.

    .venv/bin/python experiments/mcts_gopt_table.py [--episodes 100] [--mcts-episodes 20] [--end-rule R]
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
    "GOPT_var1": ["83.01", "6.72", "31.78", "95.59", "19.80"],
    "ReorientSpace-1": ["84.05", "5.64", "32.26", "96.60", "20.01"],
    "MCTS-5": ["54.58", "18.55", "13.41", "46.95", "19.21"],
    "ReorientSpace-5": ["91.26", "3.35", "35.71", "106.71", "20.12"],
    "STEP-5": ["89.72", "3.21", "34.96", "53.89", "11.68"],
}
PRINCIPAL = ("top", "front", "left")


def _learned_or_heuristic(ckpt: str, fallback: str, k: int, w, args):
    path = CHECKPOINTS / ckpt
    if path.exists():
        recs = run_step(path, k, w, args.episodes, args.seed, end_rule=args.end_rule)
        return recs, f"learned `{ckpt}`"
    recs = run_policy(fallback, k, w, args.episodes, args.seed, faces=PRINCIPAL,
                      end_rule=args.end_rule)  # fmt: skip
    return recs, f"heuristic `{fallback}`"


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--mcts-episodes", type=int, default=20, help="MCTS is slow: fewer episodes")
    p.add_argument("--simulations", type=int, default=50)
    add_end_rule(p)
    args = p.parse_args()
    rule = args.end_rule
    rows = [["GOPT_var1 (ours: see placement_modules.py)", "-", "-", "-", "-", "-"],
            ["GOPT_var1 (paper)", *PAPER["GOPT_var1"]]]  # fmt: skip
    for label, ckpt, k in (("ReorientSpace-1", "reorient_space.pt", 1),
                           ("ReorientSpace-5", "reorient_space.pt", 5)):  # fmt: skip
        recs, src = _learned_or_heuristic(ckpt, "reorient-space", k, (1.0, 0.0), args)
        rows += [
            [f"{label} (ours: {src})", *row_values(summary(recs))],
            [f"{label} (paper)", *PAPER[label]],
        ]
    try:
        recs = run_policy("mcts", 5, W_PAPER, args.mcts_episodes, args.seed,
                          simulations=args.simulations, end_rule=rule)  # fmt: skip
        rows.append([f"MCTS-5 (ours, {args.simulations} sims, {args.mcts_episodes} ep)",
                     *row_values(summary(recs))])  # fmt: skip
    except (ImportError, AttributeError) as exc:
        rows.append([f"MCTS-5 (ours: unavailable: {exc})", "-", "-", "-", "-", "-"])
    rows.append(["MCTS-5 (paper)", *PAPER["MCTS-5"]])
    recs = run_step(CHECKPOINTS / "step_k5.pt", 5, W_PAPER, args.episodes, args.seed,
                    end_rule=rule)  # fmt: skip
    rows += [["STEP-5 (ours)", *row_values(summary(recs))], ["STEP-5 (paper)", *PAPER["STEP-5"]]]
    text = (
        f"# MCTS / GOPT variants / ReorientSpace / STEP-5, {args.episodes} episodes, seed {args.seed}"
        f"{rule_note(rule, f', end rule {rule}')}\n\n"
        "STEP-5 and MCTS-5 at w = (0.95, 0.05); ReorientSpace at w = (1, 0), three principal faces.\n"
        "GOPT_var1 (joint face + placement network) is owned by the GOPT engineer\n"
        "(step_sim/rl/gopt_var1.py) and evaluated by experiments/placement_modules.py, not here.\n\n"
        + markdown_table(["Method", "Uti", "Var", "Num", "Time", "VarTime"], rows)
    )
    write(args.out, f"mcts_gopt_table{rule_suffix(rule)}.md", text)


if __name__ == "__main__":
    main()

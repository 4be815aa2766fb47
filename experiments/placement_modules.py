"""Placement modules compared: the heuristic baselines with `heuristic`, `contact` and the
learned (GOPT-like) placement, on the same seeded episodes, beside the paper's rows.

Episodes are seeded exactly as ``step-sim evaluate`` seeds them (so the `heuristic` rows
reproduce experiments/results/baselines.md), the env's faces are the policy's faces, and
the cost model is the assigned one. Writes ``placement_modules.md``.

    .venv/bin/python experiments/placement_modules.py [--episodes 100] [--checkpoint PATH]
"""

from __future__ import annotations

import json
import time
from pathlib import Path

from common import CHECKPOINTS, markdown_table, parser, row_values, summary, write

from step_sim.files import write_text

PAPER = {
    "TopFaceSpace-1": ("75.59", "57.87"),
    "ReorientSpace-1": ("84.05", "96.60"),
    "ReorientSpace-5": ("91.26", "106.71"),
    "ReorientTime-1": ("75.98", "36.08"),
}
ROWS = (
    ("TopFaceSpace-1", "top-face-space", 1),
    ("ReorientSpace-1", "reorient-space", 1),
    ("ReorientSpace-5", "reorient-space", 5),
    ("ReorientTime-1", "reorient-time", 1),
)


def run_rows(policy_name: str, k: int, placement: str, episodes: int, seed: int,
             placement_checkpoint: str | None = None) -> tuple[list[dict], int | None]:  # fmt: skip
    """A row's episodes, the env offering the policy's faces (``EpisodeSpec`` default), and
    how many proposals the learned module's heuristic fallback made (None: not learned).
    ``placement_checkpoint``: the learned module's network."""
    from step_sim.episode_checks import LEARNED_PLACEMENTS
    from step_sim.episodes import EpisodeSpec
    from step_sim.packing.preference import DEFAULT_PREFERENCE

    learned = placement in LEARNED_PLACEMENTS
    # as the baselines table; these heuristics ignore the preference
    spec = EpisodeSpec(policy=policy_name, buffer_size=k, preference=DEFAULT_PREFERENCE,
                       seed=seed, placement=placement,
                       placement_checkpoint=placement_checkpoint if learned else None)  # fmt: skip
    episode = spec.build()
    recs = episode.play_run(episodes)
    return recs, episode.env.placement.fallbacks if learned else None


def run_var1(checkpoint: str, episodes: int, seed: int) -> tuple[list[dict], int]:
    """GOPT_var1's episodes (buffer 1, its principal faces, space only) and its fallbacks."""
    from step_sim.episodes import EpisodeSpec

    spec = EpisodeSpec(policy="gopt-var1", checkpoint=checkpoint, buffer_size=1,
                       preference=(1.0, 0.0), seed=seed)  # fmt: skip
    episode = spec.build()
    recs = episode.play_run(episodes)
    return recs, episode.policy.placement.fallbacks


def main() -> None:
    p = parser(__doc__)
    p.add_argument("--checkpoint", default=str(CHECKPOINTS / "gopt_placement.pt"))
    p.add_argument("--var1-checkpoint", default=str(CHECKPOINTS / "gopt_var1.pt"))
    p.add_argument(
        "--only",
        choices=("all", "modules", "cem", "var1", "none"),
        default="all",
        help="recompute only these rows (the others come from placement_modules.json)",
    )
    args = p.parse_args()
    cache = args.out / "placement_modules.json"
    done = json.loads(cache.read_text()) if cache.exists() and args.only != "all" else {}
    if args.only in ("all", "modules"):
        for label, name, k in ROWS:
            for mod in ("heuristic", "contact", "learned", "learned-contactkey"):
                t = time.perf_counter()
                recs, fallbacks = run_rows(name, k, mod, args.episodes, args.seed, args.checkpoint)
                dt = (time.perf_counter() - t) / args.episodes
                pname = mod if fallbacks is None else f"{mod} ({fallbacks} fallbacks)"
                done[f"{label}|{mod}"] = [label, pname, *row_values(summary(recs)), f"{dt:.3f}"]
                print(done[f"{label}|{mod}"], flush=True)
    if args.only in ("all", "cem"):
        for label, name, k in ROWS:
            t = time.perf_counter()
            recs, _ = run_rows(name, k, "cem", args.episodes, args.seed)
            dt = (time.perf_counter() - t) / args.episodes
            done[f"{label}|cem"] = [label, "cem", *row_values(summary(recs)), f"{dt:.3f}"]
            print(done[f"{label}|cem"], flush=True)
    if args.only in ("all", "var1") and Path(args.var1_checkpoint).exists():
        t = time.perf_counter()
        recs, fb = run_var1(args.var1_checkpoint, args.episodes, args.seed)
        dt = (time.perf_counter() - t) / args.episodes
        done["GOPT_var1|joint"] = [
            "GOPT_var1", f"joint ({fb} fallbacks)", *row_values(summary(recs)), f"{dt:.3f}"
        ]  # fmt: skip
        print(done["GOPT_var1|joint"], flush=True)
    args.out.mkdir(parents=True, exist_ok=True)
    write_text(cache, json.dumps(done, indent=1) + "\n")
    rows, cols = [], ["Method", "Placement", "Uti", "Var", "Num", "Time", "VarTime", "s/episode"]
    for label, _, _ in ROWS:
        rows += [
            done[f"{label}|{m}"]
            for m in ("heuristic", "contact", "learned", "learned-contactkey", "cem")
            if f"{label}|{m}" in done
        ]
        rows.append([label, "(paper: GOPT)", PAPER[label][0], "-", "-", PAPER[label][1], "-", "-"])
    if "GOPT_var1|joint" in done:
        rows.append(done["GOPT_var1|joint"])
    rows.append(["GOPT_var1", "(paper)", "83.01", "6.72", "31.78", "95.59", "19.80", "-"])
    text = (
        f"# Placement modules: heuristic vs contact vs learned (GOPT-like), "
        f"{args.episodes} episodes, seed {args.seed}\n\n"
        "Generated by `experiments/placement_modules.py`. Same seeded item streams for every "
        "row (those of `step-sim evaluate --seed 0`), assigned costs, 10x10x10 bin, dims "
        "1..5; the env's faces are the policy's faces. `learned` is "
        f"`{Path(args.checkpoint).name}` (see `step_sim/rl/learned_placement.py`; "
        "fallbacks = proposals taken from the heuristic because no EMS-corner candidate was "
        "feasible; `learned-contactkey`: the same module and network, but its proposals' key, "
        "which the baselines use to pick the face, is the `contact` module's score of the "
        "chosen position instead of its (z, x, y) rank). The paper's rows use its learned "
        "GOPT placement. `cem`: the linear afterstate placement whose 16 weights the "
        "cross-entropy method learned on its own seeded streams "
        "(`assets/checkpoints/placement_cem.json`, `step_sim/packing/placement_cem.py`; "
        "intervals in `k1_targets.md`). s/episode is wall "
        "time on a shared 2-core CPU (indicative only). GOPT_var1 "
        f"(`{Path(args.var1_checkpoint).name}`): buffer 1, three principal faces, one network "
        "choosing face and placement jointly (`step_sim/rl/gopt_var1.py`).\n\n"
        "Training (`step-sim train --config gopt-placement` / `gopt-var1`, logs in `placement_modules/`): "
        "behaviour cloning from the `contact` module's choices, then PPO on the volume "
        "reward, 1 torch thread; `gopt_placement.pt` 14.1 CPU-minutes (BC 4.2 + 260 PPO "
        "updates), `gopt_var1.pt` (`--set faces=top,front,left --set bc_episodes=300 --set "
        "bc_epochs=10 --set max_minutes=10`) 10 CPU-minutes (BC 3.5 + ~100 PPO updates).\n\n"
        + markdown_table(cols, rows)
    )
    write(args.out, "placement_modules.md", text)


if __name__ == "__main__":
    main()

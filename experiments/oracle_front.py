"""How far can the time end of the front go when the whole stream is known? A clairvoyant
beam search, a reference for issue #12's hypervolume targets.

The learner's k = 3 / 5 fronts stop at about 43-45 time units, the paper's k = 5 front is
read as reaching about 81 % in about 32 (``time_floor.md`` bounds the time of n items
from below, fit ignored). This search plays each episode with every future arrival known:
the env is deterministic given its seed, so a child state is the env after a real step. At
each depth every valid item-face of each of ``beam`` states is expanded, and the ``beam``
children with the best ``volume share - lam * time / scale`` are kept (all children at a
depth have placed the same number of items, so the partial score compares like with like).
The best finished episode by the same score is the episode's point; ``lam`` is
w_time / w_space of a preference. It is a search, not a bound: an online policy cannot see
the arrivals, so the search's points are what a perfect forecaster could at least reach.

    python experiments/oracle_front.py --buffer 5 --episodes 20 --beam 6

The searched episodes end by ``--end-rule`` (default ``head-fits-nowhere``, the rule whose
episode ends match the paper's). Writes ``oracle_front_k{K}.md`` and ``.json`` under
``none-fits``, ``oracle_front_k{K}_head.md`` and ``.json`` under ``head-fits-nowhere``
(``--tag`` follows: ``oracle_front_k1_head_s2``).
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np
from common import (
    add_end_rule,
    interval,
    markdown_table,
    parser,
    read_sweep,
    rule_note,
    rule_suffix,
    shown,
    with_interval,
    write,
)

from step_sim.episodes import EpisodeSpec
from step_sim.errors import ConfigError
from step_sim.files import write_json
from step_sim.packing import FACES, PackingEnv
from step_sim.rl.pareto import hypervolume, pareto_mask
from step_sim.seeds import episode_seeds

W_SPACE = (0.3, 0.5, 0.7, 0.85, 0.95)
"""Preferences searched (w_time = 1 - w_space)."""


def oracle_env(buffer: int, placement: str, end_rule: str = "none-fits") -> PackingEnv:
    """The searched env: buffer ``buffer``, every face offered, ``placement``, assigned
    costs, episodes ending by ``end_rule`` (no policy plays it: the search expands every
    valid item-face)."""
    return EpisodeSpec(buffer_size=buffer, placement=placement, faces=FACES,
                       end_rule=end_rule).make_env()  # fmt: skip


def beam_episode(
    env: PackingEnv, seed: int, lam: float, beam: int, end_weight: float = 0.0
) -> tuple[float, float, int]:
    """(util %, time, items) of the best finished episode the beam search finds.
    ``end_weight`` > 0 ranks the unfinished children lower by that much times their share
    of valid actions: a pull towards states near their end, since at a high w_time an
    episode that ends sooner places fewer items and costs less time."""
    env.reset(seed=seed)
    scale = float(env.cost_model.scale)
    states = [env.snapshot()]
    best: tuple[float, float, float, int] | None = None
    while states:
        children: list[tuple[float, tuple]] = []
        for snap in states:
            env.restore(snap)
            for a in np.flatnonzero(env.action_mask):
                env.restore(snap)
                _, done = env.step_fast(int(a))
                util, t = env.bin.utilization, env.total_time
                score = util - lam * t / scale
                if done:
                    if best is None or score > best[0]:
                        best = (score, 100.0 * util, t, len(env.placements))
                else:
                    near_end = end_weight * float(env.action_mask.mean())
                    children.append((score - near_end, env.snapshot()))
        children.sort(key=lambda c: -c[0])
        states = [s for _, s in children[:beam]]
    assert best is not None  # an episode always ends
    return best[1], best[2], best[3]


def search_points(
    env: PackingEnv, seeds: list[int], w_space, beam: int, end_weight: float = 0.0
) -> list[dict]:
    """One point per preference: the episodes' (util, time, items) and their means."""
    points = []
    for w in w_space:
        t0 = time.time()
        eps = np.array([beam_episode(env, s, (1 - w) / w, beam, end_weight) for s in seeds])
        points.append({"w_space": w, "util": interval(eps[:, 0]), "time": interval(eps[:, 1]),
                       "items": float(eps[:, 2].mean()), "seconds": time.time() - t0,
                       "episodes": eps.tolist()})  # fmt: skip
        print({k: v for k, v in points[-1].items() if k != "episodes"}, flush=True)
    return points


def read_front(path: Path, seed: int, episodes: int, end_rule: str = "none-fits") -> np.ndarray:
    """(n, 2) util %, time of a sweep's ``pareto.csv`` (``pareto_fronts.py``), after checking
    by its ``hypervolume.json`` that the sweep played the same episodes, ended by
    ``end_rule``."""
    sweep = read_sweep(path.parent, end_rule=end_rule)
    made = (sweep["hv"].get("seed"), sweep["hv"].get("episodes"))
    if made != (seed, episodes):
        raise ConfigError(f"--front {path}: its sweep's seed / episodes {made[0]} / {made[1]} "
                          f"are not this search's {seed} / {episodes}")  # fmt: skip
    return np.array([[float(r["util_mean"]), float(r["time_mean"])] for r in sweep["rows"]])


def _hv(points: np.ndarray) -> float:
    return hypervolume(points[:, 0] / 100, points[:, 1]) if len(points) else 0.0


def main() -> None:
    p = parser(__doc__, episodes=20)
    p.add_argument("--buffer", type=int, default=5)
    p.add_argument("--beam", type=int, default=6)
    p.add_argument("--placement", default="cem-fits")
    p.add_argument("--w-space", type=float, nargs="+", default=W_SPACE,
                   help="preferences to search (w_time = 1 - w_space)")  # fmt: skip
    p.add_argument("--end-weight", type=float, default=0.0,
                   help="pull the beam towards states near their end (see beam_episode)")  # fmt: skip
    p.add_argument("--tag", default="", help="suffix of the output files' names")
    p.add_argument("--front", type=Path, help="a network sweep's pareto.csv on the same "
                   "episodes (same --seed, --episodes): its hypervolume alone and with these "
                   "points")  # fmt: skip
    p.add_argument("--tabulate", action="store_true",
                   help="rewrite the table from the existing .json, without searching")  # fmt: skip
    add_end_rule(p)
    args = p.parse_args()
    name = f"oracle_front_k{args.buffer}{rule_suffix(args.end_rule)}{args.tag}"
    if args.tabulate:
        saved_path = args.out / f"{name}.json"
        if not saved_path.is_file():
            raise ConfigError(f"--tabulate: no search saved at {saved_path}; run the search "
                              "with the same --buffer, --tag and --out first")  # fmt: skip
        saved = json.loads(saved_path.read_text())
        points = saved["points"]
        for key in ("buffer", "episodes", "seed", "beam", "placement", "end_weight"):
            setattr(args, key, saved[key])
        args.w_space = [q["w_space"] for q in points]
    else:
        env = oracle_env(args.buffer, args.placement, args.end_rule)
        points = search_points(env, [s.env for s in episode_seeds(args.seed, args.episodes)], args.w_space,
                               args.beam, args.end_weight)  # fmt: skip
    ours = np.array([[q["util"]["mean"], q["time"]["mean"]] for q in points])
    hv = _hv(ours)
    front = pareto_mask(ours[:, 0], ours[:, 1])
    rows = [[f"{q['w_space']:.2f}", with_interval(q["util"]), with_interval(q["time"]),
             f"{q['items']:.2f}",
             "yes" if f else ""] for q, f in zip(points, front, strict=True)]  # fmt: skip
    head = (f"# Clairvoyant beam search, k = {args.buffer} ({args.episodes} episodes, seed "
            f"{args.seed}, beam {args.beam}, placement {args.placement}"
            f"{rule_note(args.end_rule, f', end rule {args.end_rule}')})\n\n"
            f"Command: `python experiments/oracle_front.py --buffer {args.buffer} --episodes "
            f"{args.episodes} --beam {args.beam} --seed {args.seed} --end-weight "
            f"{args.end_weight:g} --w-space "
            f"{' '.join(str(w) for w in args.w_space)}"
            f"{f' --tag {args.tag}' if args.tag else ''}"
            f"{rule_note(args.end_rule, f' --end-rule {args.end_rule}')}`. Assigned costs; 95 % "
            f"bootstrap intervals over episodes. Hypervolume of these points (reference util "
            f"0.70, time 70): **{hv:.2f}**.\n\n")  # fmt: skip
    summary = {"hypervolume": hv}
    if args.front is not None:
        net = read_front(args.front, args.seed, args.episodes, args.end_rule)
        summary |= {"front": shown(args.front), "front_hypervolume": _hv(net),
                    "union_hypervolume": _hv(np.vstack([net, ours]))}  # fmt: skip
        head += (f"The network's sweep on the same episodes (`{shown(args.front)}`): "
                 f"hypervolume {summary['front_hypervolume']:.2f}; with these points added: "
                 f"**{summary['union_hypervolume']:.2f}**.\n\n")  # fmt: skip
    table = markdown_table(["w_space", "util %", "time", "items", "on front"], rows)
    out = write(args.out, f"{name}.md", head + table + "\n")
    write_json(out.with_suffix(".json"), {"buffer": args.buffer, "episodes": args.episodes,
               "seed": args.seed, "beam": args.beam, "placement": args.placement,
               "end_weight": args.end_weight,
               **({"end_rule": args.end_rule} if rule_suffix(args.end_rule) else {}),
               **summary, "points": points})  # fmt: skip
    print(out)


if __name__ == "__main__":
    main()

"""Shared helpers of the experiment scripts: run policies on seeded episodes, format rows.

Every script evaluates shipped checkpoints (``assets/checkpoints``) and the registry
baselines on the same item streams (episode seeds from ``SeedSequence(seed)``), and
writes a markdown table beside the paper's numbers under ``experiments/results/``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from step_sim.files import write_text
from step_sim.packing.faces import FACES

ROOT = Path(__file__).resolve().parents[1]
CHECKPOINTS = ROOT / "assets" / "checkpoints"
RESULTS = ROOT / "experiments" / "results"
W_PAPER = (0.95, 0.05)
PAPER_STEP = {1: (81.76, 53.84), 3: (87.45, 54.89), 5: (89.72, 53.89)}
"""The paper's STEP-k rows at W_PAPER (util %, time): its buffer-generalization table."""


def shown(path) -> str:
    """``path`` relative to the repository when inside it (tables should not name this
    machine's directories)."""
    p = Path(path).resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(path)


TUNING_SEED = 999
"""Root seed of the tuning episodes (seeds of SeedSequence(999)): choosing among
checkpoints or policies happens there, never on the fronts' evaluation seeds."""
SWEEP_EXTRA_W = (0.875, 0.925, 0.96, 0.97, 0.98, 0.99)
"""w_space values the Pareto sweeps add to their uniform ones, where the front bends."""
PAPER_END_RULE = "head-fits-nowhere"
"""The end rule whose episode ends match the paper's (``results/end_rule.md``): the default
of the paper-reproduction scripts (``pareto_fronts.py``, ``k1_targets.py``,
``learner_targets.py``, ``oracle_front.py``, ``main_table.py``, ``buffer_generalization.py``,
``mcts_gopt_table.py``); ``--end-rule none-fits`` gives the env's own
default, under which their committed tables without a rule suffix were made."""
RULE_SUFFIX = {"none-fits": "", "head-fits-nowhere": "_head"}
"""The name suffix of an end rule's output files and sweep folders: none for ``none-fits``
(the names every table had before the option), ``_head`` for ``head-fits-nowhere``."""


def parser(doc: str, episodes: int = 100) -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(description=doc.splitlines()[0])
    p.add_argument("--episodes", type=int, default=episodes, help="episodes per row")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", type=Path, default=RESULTS)
    return p


def add_end_rule(p: argparse.ArgumentParser) -> None:
    """``--end-rule`` (``packing.end_rules.END_RULES``), default :data:`PAPER_END_RULE`."""
    from step_sim.packing.end_rules import END_RULES

    p.add_argument("--end-rule", choices=END_RULES, default=PAPER_END_RULE,
                   help=f"when an episode ends (default {PAPER_END_RULE}: the rule whose "
                        "episode ends match the paper's; none-fits: the env's default, the "
                        "committed tables without a _head suffix)")  # fmt: skip


def rule_suffix(end_rule: str) -> str:
    """:data:`RULE_SUFFIX` of ``end_rule`` (an unknown name fails listing the rules)."""
    from step_sim.packing.end_rules import end_rule as parse

    return RULE_SUFFIX[parse(end_rule).value]


def rule_note(end_rule: str, text: str) -> str:
    """``text`` under any rule but ``none-fits``, else "": tables name a rule other than
    the env's default, so tables made under ``none-fits`` keep their bytes."""
    return "" if rule_suffix(end_rule) == "" else text


def run_step(checkpoint: Path, buffer: int, preference, episodes: int, seed: int, **fields) -> list[dict]:  # fmt: skip
    """Greedy STEP episodes, batched (:func:`run_step_prefs` at one preference)."""
    return run_step_prefs(checkpoint, buffer, [preference], episodes, seed, **fields)[0]


def run_step_prefs(checkpoint: Path, buffer: int, preferences, episodes: int, seed: int,
                   **fields) -> list[list[dict]]:  # fmt: skip
    """Greedy episodes of a STEP checkpoint for several preferences at once,
    records[pref][episode] (``step_sim.episodes.play_preferences``): the env of the
    ``EpisodeSpec`` of ``fields`` (e.g. ``placement``, ``cost_model``, ``end_rule``), the
    checkpoint's faces and placement module where they name none."""
    from step_sim.episode_sweeps import play_preferences
    from step_sim.episodes import EpisodeSpec

    spec = EpisodeSpec(policy="step", checkpoint=str(checkpoint), buffer_size=buffer, seed=seed,
                       **fields)  # fmt: skip
    return play_preferences(spec, preferences, episodes)


def sweep_checkpoint(checkpoint, buffer: int, episodes: int, out: Path, seed: int = 0,
                     placement: str | None = None, points: int = 21, extra=(),
                     end_rule: str = "none-fits") -> dict:  # fmt: skip
    """A STEP checkpoint's Pareto sweep written to ``out`` (``step_sim.episodes.pareto_sweep``,
    as `step-sim pareto`), its episodes ending by ``end_rule``: its hypervolume.json (which
    names a rule other than ``none-fits`` in ``end_rule``)."""
    from step_sim.episode_sweeps import pareto_sweep
    from step_sim.episodes import EpisodeSpec

    spec = EpisodeSpec(policy="step", checkpoint=str(checkpoint), buffer_size=buffer, seed=seed,
                       placement=placement, end_rule=end_rule)  # fmt: skip
    return pareto_sweep(spec, episodes, out, points=points, extra=extra)


HV_PREFERENCES = (0.0, 0.25, 0.5, 0.75, 0.8, 0.85, 0.9, 0.93, 0.95, 0.97, 1.0)
"""w_space of the short sweeps (search_fronts.py, the ablation's hypervolume column)."""


def hypervolume_of(checkpoint: Path, buffer: int, episodes: int, seed: int) -> float:
    """Hypervolume (util 0.70, time 70) of a checkpoint's greedy sweep over HV_PREFERENCES."""
    from step_sim.packing.metrics import summarize
    from step_sim.rl.pareto import hypervolume

    prefs = [(w, 1.0 - w) for w in HV_PREFERENCES]
    s = [summarize(r) for r in run_step_prefs(checkpoint, buffer, prefs, episodes, seed)]
    util = np.array([x["util_mean"] for x in s]) / 100
    return hypervolume(util, np.array([x["time_mean"] for x in s]))


def run_policy(name: str, buffer: int, preference, episodes: int, seed: int, faces=FACES,
               **fields) -> list[dict]:  # fmt: skip
    """Episodes of a registry policy, seeded exactly as `step-sim evaluate` seeds them: the
    ``EpisodeSpec`` of ``fields`` (``placement``, ``cost_model``, ``checkpoint``,
    ``policy_options`` ...). ``faces``: the faces the env offers; every face by default, as
    these tables were made (None: the policy's own faces, as `step-sim evaluate`)."""
    from step_sim.episodes import EpisodeSpec

    spec = EpisodeSpec(policy=name, buffer_size=buffer, preference=preference, seed=seed,
                       faces=faces, **fields)  # fmt: skip
    return spec.build().play_run(episodes)


def summary(records: list[dict]) -> dict:
    from step_sim.packing.metrics import summarize

    return summarize(records)


COLUMNS = ["util_mean", "util_std", "num", "time_mean", "time_std"]


def row_values(s: dict, keys=COLUMNS) -> list[str]:
    return [
        f"{s[k]:.2f}" if isinstance(s.get(k), int | float) else str(s.get(k, "-")) for k in keys
    ]


def interval(values) -> dict:
    """Mean of ``values`` with its 95 % bootstrap interval, rounded for tables."""
    from step_sim.stats import bootstrap_mean

    iv = bootstrap_mean(values)
    return {"mean": round(iv.value, 2), "lo": round(iv.lo, 2), "hi": round(iv.hi, 2)}


def with_interval(iv: dict) -> str:
    """``mean [lo, hi]`` of an :func:`interval` dict."""
    return f"{iv['mean']:.2f} [{iv['lo']:.2f}, {iv['hi']:.2f}]"


def normal_interval(mean: float, sd: float, n: int) -> str:
    """``mean [lo, hi]``, the normal 95 % interval of a mean of n (sweep rows keep sd only)."""
    h = 1.96 * sd / np.sqrt(n)
    return f"{mean:.2f} [{mean - h:.2f}, {mean + h:.2f}]"


def sweep_suffix(placement: str | None, seed: int, end_rule: str = "none-fits") -> str:
    """The name suffix of ``pareto_fronts.py``'s files and sweep folders for a placement
    other than the checkpoint's own, an end rule other than ``none-fits`` (``_head``) and a
    seed other than 0, in that order (``pareto_cem-fits_head_s2_k3``)."""
    return (
        (f"_{placement}" if placement else "")
        + rule_suffix(end_rule)
        + (f"_s{seed}" if seed else "")
    )


def read_sweep_rows(folder: Path) -> list[dict]:
    """The rows of a sweep folder's ``pareto.csv`` (``step-sim pareto``), as strings."""
    import csv

    with open(Path(folder) / "pareto.csv", newline="") as f:
        return list(csv.DictReader(f))


def sweep_end_rule(hv: dict) -> str:
    """The end rule a sweep's hypervolume.json says its episodes ended by (absent:
    ``none-fits``, as every sweep made before the option)."""
    return hv.get("end_rule", "none-fits")


def read_sweep(folder: Path, end_rule: str | None = None) -> dict:
    """A sweep folder: ``hv`` (its hypervolume.json), ``rows`` (pareto.csv) and
    ``episodes`` (episodes.json, None for sweeps that did not keep them). ``end_rule``:
    the rule its episodes must have ended by (a sweep of another rule is a ConfigError)."""
    import json

    from step_sim.errors import ConfigError

    folder = Path(folder)
    try:
        hv = json.loads((folder / "hypervolume.json").read_text())
        rows = read_sweep_rows(folder)
    except (OSError, ValueError) as e:
        raise ConfigError(f"sweep folder {folder} is missing or unreadable ({e}); run "
                          "experiments/pareto_fronts.py for it first") from None  # fmt: skip
    if end_rule is not None and sweep_end_rule(hv) != end_rule:
        raise ConfigError(f"sweep folder {folder} was played under end rule "
                          f"{sweep_end_rule(hv)}, not {end_rule}")  # fmt: skip
    eps = folder / "episodes.json"
    return {
        "hv": hv,
        "rows": rows,
        "episodes": json.loads(eps.read_text()) if eps.is_file() else None,
    }


def dominating_row(rows: list[dict], paper_util: float, paper_time: float) -> dict | None:
    """The sweep row with util >= and time <= a paper row and the largest util margin."""
    dom = [r for r in rows
           if float(r["util_mean"]) >= paper_util and float(r["time_mean"]) <= paper_time]  # fmt: skip
    return max(dom, key=lambda r: float(r["util_mean"])) if dom else None


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def write(out: Path, name: str, text: str) -> Path:
    out.mkdir(parents=True, exist_ok=True)
    path = out / name
    write_text(path, text)
    print(text)
    return path

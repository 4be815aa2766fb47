"""The arguments that describe an episode on the ``episode`` and ``evaluate`` command
lines, and the :class:`~step_sim.episodes.EpisodeSpec` they parse into (the commands hand
the spec on; nothing past this module reads the namespace)."""

from __future__ import annotations

import argparse

from step_sim.episode_checks import PLACEMENT_CHOICES
from step_sim.episodes import EpisodeSpec
from step_sim.errors import ConfigError
from step_sim.packing.costs import ASSIGNED_COSTS, CostModelSpec
from step_sim.packing.preference import DEFAULT_PREFERENCE, Preference

DEFAULT_BUFFER = 5
"""Buffer size k of the grid commands when --buffer is not given."""


def preference(text: str) -> Preference:
    """``--preference a,b`` as a checked :class:`Preference`."""
    try:
        return Preference.of(text)
    except ConfigError as exc:  # argparse prints this one line with the option's name
        raise argparse.ArgumentTypeError(str(exc)) from None


def cost_model(text: str) -> CostModelSpec:
    """``--cost-model assigned|PATH`` (``table:PATH`` too) as a :class:`CostModelSpec`."""
    try:
        return CostModelSpec.parse(text)
    except ConfigError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_policy_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", default="reorient-space", help="policy name (see step_sim.policies)")
    p.add_argument("--buffer", type=int, default=None,
                   help=f"buffer size k (default {DEFAULT_BUFFER}; a physics task fixes its own)")  # fmt: skip
    p.add_argument("--seed", type=int, default=0)
    p.add_argument(
        "--preference",
        type=preference,
        default=DEFAULT_PREFERENCE,
        metavar="A,B",
        help=f"[w_space, w_time] (default {DEFAULT_PREFERENCE.text()})",
    )
    p.add_argument(
        "--cost-model",
        type=cost_model,
        default=ASSIGNED_COSTS,
        metavar="assigned|PATH",
        help="'assigned' or a step-sim.costs/1 JSON table",
    )
    p.add_argument("--checkpoint", default=None, help="checkpoint for learned policies")
    p.add_argument("--simulations", type=int, default=None, help="MCTS simulations per step")
    p.add_argument(
        "--placement",
        default=None,
        help=f"placement module: {' | '.join(PLACEMENT_CHOICES)} "
        "(default: the one a learned policy was trained with, else heuristic; with --sim: "
        "the tool-aware variant, heuristic-tool / contact-tool, of that module)",
    )
    p.add_argument(
        "--variable-share",
        type=float,
        default=None,
        help="share of variable items (variability study, dims 1..6)",
    )
    p.add_argument(
        "--end-rule",
        default="none-fits",
        help="when an episode ends: none-fits (nothing in the buffer fits) or "
        "head-fits-nowhere (the oldest buffer item fits nowhere; in physics the cell then "
        "closes its bin with that box on the belt)",
    )
    add_bin_arg(p)


def add_bin_arg(p: argparse.ArgumentParser) -> None:
    from step_sim.bins import BINS

    p.add_argument("--bin", default=None, choices=sorted(BINS),
                   help="packing bin: whole (11 x 14 x 10, the physical tasks' default) or "
                   "paper (the paper's 10 x 10 x 10, the grid's default)")  # fmt: skip


def episode_spec(args: argparse.Namespace, **overrides) -> EpisodeSpec:
    """The :class:`EpisodeSpec` of parsed :func:`add_policy_args` arguments (``overrides``:
    fields the command sets itself, e.g. the physics task)."""
    fields = dict(
        policy=args.policy,
        buffer_size=args.buffer,
        seed=args.seed,
        preference=args.preference,
        cost_model=args.cost_model,
        checkpoint=args.checkpoint,
        placement=args.placement,
        simulations=args.simulations,
        variable_share=args.variable_share,
        end_rule=getattr(args, "end_rule", "none-fits"),
        bin=getattr(args, "bin", None),
    )
    fields.update(overrides)
    return EpisodeSpec(**fields)

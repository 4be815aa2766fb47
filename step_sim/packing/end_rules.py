"""When a packing episode ends: the end rules an env plays (``EnvConfig.end_rule``) and
the decision each makes on the env's action mask.

The env decides after a step and after every edit of its state
(:meth:`~step_sim.packing.env.PackingEnv.ended`); records name a rule other than the
default in ``env.end_rule`` and the validator checks the name against :data:`END_RULES`.
"""

from __future__ import annotations

import enum

import numpy as np

from step_sim.errors import unknown_name
from step_sim.packing.faces import N_FACES


class EndRule(enum.StrEnum):
    """When an episode ends (``EnvConfig.end_rule``)."""

    NONE_FITS = "none-fits"
    """No item-face in the buffer fits: a box that fits nowhere waits in the buffer while
    later ones keep filling gaps (the default)."""
    HEAD_FITS_NOWHERE = "head-fits-nowhere"
    """The oldest item in the buffer (position 0, the head of the conveyor) has no
    feasible item-face, or nothing fits at all: a real cell cannot hold the head box
    forever, so the bin is closed."""


CLOSED_REASON = "the head box fits nowhere: the bin is closed with it on the conveyor"
"""Why a physics episode under ``head-fits-nowhere`` ended on its head box (the record's
``sim.closed.reason``)."""
END_RULES = tuple(r.value for r in EndRule)
"""The end rules by name (``none-fits`` is the default)."""


def end_rule(value: str | EndRule) -> EndRule:
    """The :class:`EndRule` named ``value`` (an unknown name fails listing the rules)."""
    try:
        return EndRule(value)
    except ValueError:
        raise unknown_name("end rule", value, END_RULES) from None


def episode_over(rule: EndRule, mask: np.ndarray) -> bool:
    """Whether an episode whose action mask is ``mask`` is over by ``rule``: nothing fits,
    or (``head-fits-nowhere``) the oldest buffer item, position 0 (the mask's first
    ``N_FACES`` actions), has no feasible item-face."""
    if not mask.any():
        return True
    if rule is EndRule.HEAD_FITS_NOWHERE:
        return not bool(mask[:N_FACES].any())
    return False


def closed_on_head(rule: EndRule, mask: np.ndarray) -> bool:
    """Whether ``rule`` ends the episode on the head item alone: ``head-fits-nowhere`` with
    the oldest buffer item's item-faces all infeasible while another item-face still fits
    (a physical cell closes its bin with the head box on the conveyor)."""
    return rule is EndRule.HEAD_FITS_NOWHERE and bool(mask.any()) and not bool(mask[:N_FACES].any())

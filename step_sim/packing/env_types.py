"""Moved to :mod:`step_sim.packing.end_rules`; this name stays importable only until
``step_sim/episodes.py`` imports the end rules from there."""

from step_sim.packing.end_rules import END_RULES, EndRule, end_rule

__all__ = ["END_RULES", "EndRule", "end_rule"]

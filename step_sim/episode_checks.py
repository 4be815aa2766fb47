"""The checks of an episode's spec (``step_sim.episodes.EpisodeSpec``): every field is
checked and normalised when the spec is made, so a bad value fails in one line naming the
problem and the allowed values (``step_sim.errors``) before anything is built; and the
names the fields may take (start rules, placement modules, policy fields).

Physics fields are checked against the task registry only for a physics spec, so a grid
spec never imports mujoco.
"""

from __future__ import annotations

from pathlib import Path

from step_sim.checks import number
from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.costs import CostModelSpec
from step_sim.packing.faces import FACES
from step_sim.packing.placements import PLACEMENTS
from step_sim.packing.preference import Preference

START_RULES = ("wilson", "fastest-mean", "no-fail")
"""How a physics action's first speed level is chosen (``bridge.setup.start_levels``); the
first, ``wilson``, is the default."""
# the learned modules need torch: named here, built by step_sim.episodes, never in packing
LEARNED_PLACEMENTS = {"learned": "position", "learned-contactkey": "contact"}
PLACEMENT_CHOICES = (*PLACEMENTS, *LEARNED_PLACEMENTS)


POLICY_FIELDS = ("buffer_size", "checkpoint", "simulations")
"""Policy factory arguments that are spec fields of their own (never ``policy_options``)."""


def check_spec(spec) -> None:
    """Check and normalise every field of ``spec`` (an ``EpisodeSpec``, being made): a bad
    value fails in one line that names it and what is allowed, before any model is built."""
    from step_sim.policies import POLICIES

    if spec.policy not in POLICIES:
        raise unknown_name("policy", spec.policy, POLICIES)
    check_env_fields(spec)
    _set(spec, "preference", Preference.of(spec.preference))
    if spec.index < 0:
        raise ConfigError(f"episode index {spec.index} must be >= 0")
    if spec.buffer_size is not None and spec.buffer_size < 1:
        raise ConfigError(f"buffer size {spec.buffer_size} must be >= 1")
    cost = CostModelSpec.parse(spec.cost_model)
    _set(spec, "cost_model", cost)
    if not cost.assigned and not Path(cost.table).is_file():
        raise ConfigError(
            f"cost model {cost.table!r} does not exist; allowed: 'assigned' or the "
            "path of a step-sim.costs/1 table"
        )
    if spec.checkpoint is not None and not Path(spec.checkpoint).is_file():
        raise ConfigError(f"checkpoint {spec.checkpoint!r} does not exist")
    if spec.placement is not None and spec.placement not in PLACEMENT_CHOICES:
        raise unknown_name("placement module", spec.placement, PLACEMENT_CHOICES)
    if spec.simulations is not None and spec.simulations < 1:
        raise ConfigError(f"simulations {spec.simulations} must be >= 1")
    if spec.start_rule not in START_RULES:
        raise unknown_name("start-level rule", spec.start_rule, START_RULES)
    if spec.drop_floor is not None:
        _set(spec, "drop_floor", Path(spec.drop_floor))
        if not spec.drop_floor.is_file():
            raise ConfigError(
                f"drop floor {str(spec.drop_floor)!r} does not exist; allowed: None or a "
                "cost table with a drops.start block (calibrate --start-carries)"
            )
    _set(spec, "seal_scale", number(spec.seal_scale, "seal scale"))
    from step_sim.packing.end_rules import end_rule

    rule = end_rule(spec.end_rule)
    _set(spec, "end_rule", rule.value)
    if spec.task is None:
        if spec.max_items is not None or spec.video is not None:
            raise ConfigError("max_items and video need a physics task")
        if spec.seal_scale != 1.0:
            raise ConfigError(
                f"seal scale {spec.seal_scale:g} needs a physics task (the grid has no seal)"
            )
        return
    from step_sim.sim.gripper import check_seal_scale
    from step_sim.sim.registry import TASKS  # physics specs only: no mujoco for the grid

    check_seal_scale(spec.seal_scale)  # one line naming the allowed range

    if spec.task not in TASKS:
        raise unknown_name("task", spec.task, TASKS)
    k = TASKS[spec.task].buffer_size
    if spec.buffer_size not in (None, k):
        raise ConfigError(f"buffer size {spec.buffer_size}: task {spec.task} has k={k}")
    if spec.max_items is not None and spec.max_items < 1:
        raise ConfigError(f"max_items {spec.max_items} must be >= 1")
    if spec.video is not None and Path(spec.video).suffix.lower() != ".mp4":
        raise ConfigError(f"video {str(spec.video)!r} must end in .mp4")


def check_env_fields(spec) -> None:
    """Check and normalise ``bin``, ``faces``, ``policy_options`` and
    ``placement_checkpoint``."""
    from step_sim.bins import grid_bin

    if spec.bin is not None:
        grid_bin(spec.bin)  # one line naming the bins
    if spec.faces is not None:
        faces = (spec.faces,) if isinstance(spec.faces, str) else tuple(spec.faces)
        if not faces:
            raise ConfigError("faces must name at least one face (None: the policy's)")
        for face in faces:
            if face not in FACES:
                raise unknown_name("face", face, FACES)
        _set(spec, "faces", faces)
    options = spec.policy_options
    pairs = options.items() if isinstance(options, dict) else options
    pairs = [(str(k), v) for k, v in pairs]
    if len({k for k, _ in pairs}) != len(pairs):
        raise ConfigError(f"policy options {pairs} name an option twice")
    options = tuple(sorted(pairs, key=lambda kv: kv[0]))
    for key, value in options:
        if key in POLICY_FIELDS:
            raise ConfigError(f"policy option {key!r} is the spec field {key!r}, not an option")
        if not isinstance(value, bool | int | float | str):
            raise ConfigError(f"policy option {key!r}: {value!r} is not a number or text")
    _set(spec, "policy_options", options)
    if spec.placement_checkpoint is not None:
        if spec.placement not in LEARNED_PLACEMENTS:
            raise ConfigError(
                f"placement_checkpoint needs a learned placement ({', '.join(LEARNED_PLACEMENTS)}),"
                f" not {spec.placement!r}"
            )
        if not Path(spec.placement_checkpoint).is_file():
            raise ConfigError(
                f"placement checkpoint {str(spec.placement_checkpoint)!r} does not exist"
            )


def _set(spec, name: str, value) -> None:
    """Store a normalised field on the frozen spec being made."""
    object.__setattr__(spec, name, value)

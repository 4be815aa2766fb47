"""Arguments and helpers shared by the ``episode`` and ``evaluate`` commands."""

from __future__ import annotations

import argparse

import numpy as np

from step_sim.episodes import (  # noqa: F401 - re-exported for the commands
    LEARNED_PLACEMENTS,
    PLACEMENT_CHOICES,
    cost_model_spec,
    resolve_placement,
)
from step_sim.errors import ConfigError
from step_sim.packing.preference import DEFAULT_PREFERENCE, Preference

DEFAULT_BUFFER = 5
"""Buffer size k of the grid commands when --buffer is not given."""


def preference(text: str) -> Preference:
    """``--preference a,b`` as a checked :class:`Preference`."""
    try:
        return Preference.of(text)
    except ConfigError as exc:  # argparse prints this one line with the option's name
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
        default="assigned",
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


def build(args: argparse.Namespace):
    """(env, policy) for the parsed arguments; the env uses the policy's faces."""
    from step_sim.packing import FACES, PackingEnv
    from step_sim.policies import make_policy

    if args.buffer < 1:
        raise ConfigError(f"--buffer {args.buffer} must be >= 1")
    kwargs = {"buffer_size": args.buffer}
    if args.checkpoint is not None:
        kwargs["checkpoint"] = args.checkpoint
    if args.simulations is not None:
        kwargs["simulations"] = args.simulations
    policy = make_policy(args.policy, **kwargs)
    cost = cost_model_spec(args.cost_model)
    # a policy that chooses placements itself (GOPT_var1) brings its own placement module
    # otherwise the asked module, else the one the policy was trained with, else heuristic
    asked = getattr(args, "placement", None) or getattr(policy, "trained_placement", "heuristic")
    placement = getattr(policy, "placement", None) or resolve_placement(asked)
    env = PackingEnv(
        buffer_size=args.buffer,
        cost_model=cost,
        faces=tuple(getattr(policy, "faces", FACES)),
        variable_share=args.variable_share,
        placement=placement,
    )
    if hasattr(policy, "bind"):
        policy.bind(env)
    return env, policy


def file_sha256(path) -> str:
    """The SHA-256 (hex) of a file's bytes."""
    import hashlib
    from pathlib import Path

    h = hashlib.sha256()
    with open(Path(path), "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def checkpoint_ref(checkpoint) -> dict | None:
    """What a record says of its checkpoint: ``{"path", "sha256"}`` (None: no checkpoint)."""
    if checkpoint is None:
        return None
    return {"path": str(checkpoint), "sha256": file_sha256(checkpoint)}


def episode_inputs(
    policy: str,
    k: int,
    seed: int,
    placement: str,
    cost_model: str,
    checkpoint,
    simulations,
    variable_share,
    preference,
    episodes: int,
    **physics,
) -> dict:
    """Everything that defines a run's episodes, as plain data: files by the SHA-256 of
    their bytes (a checkpoint or cost table edited in place, or two files of one name,
    are other inputs), ``physics``: the task, the action limit and the cell settings."""
    cost = "assigned"
    if cost_model != "assigned":
        cost = {"table_sha256": file_sha256(cost_model_spec(cost_model)[len("table:") :])}
    ckpt = checkpoint_ref(checkpoint)
    return {
        "policy": policy,
        "k": int(k),
        "seed": int(seed),
        "placement": placement,
        "cost_model": cost,
        "checkpoint_sha256": None if ckpt is None else ckpt["sha256"],
        "simulations": simulations,
        "variable_share": variable_share,
        "preference": [float(w) for w in preference],
        "episodes": int(episodes),
        **physics,
    }


def inputs_digest(inputs: dict) -> str:
    """First 10 hex digits of the SHA-256 of ``inputs`` as canonical JSON."""
    import hashlib
    import json

    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:10]


def record_stem(args: argparse.Namespace, env, episodes: int = 1) -> str:
    """A record file name unique for the run's inputs: ``{policy}-k{buffer}-s{seed}-{hash}``,
    ``hash`` the :func:`inputs_digest` of :func:`episode_inputs` (placement, cost table
    and checkpoint file hashes, MCTS simulations, variable share, preference, episodes)."""
    inputs = episode_inputs(
        args.policy, args.buffer, args.seed, env.placement.name, args.cost_model,
        args.checkpoint, args.simulations, args.variable_share, args.preference, episodes,
    )  # fmt: skip
    return f"{args.policy}-k{args.buffer}-s{args.seed}-{inputs_digest(inputs)}"


def episode_seeds(seed: int, n: int) -> list[tuple[int, np.random.Generator]]:
    """(env seed, policy generator) per episode, children of SeedSequence(seed)."""
    out = []
    for child in np.random.SeedSequence(seed).spawn(n):
        env_child, pol_child = child.spawn(2)
        out.append((int(env_child.generate_state(1)[0] >> 1), np.random.default_rng(pol_child)))
    return out


def run_episode(env, policy, env_seed: int, rng: np.random.Generator, pref) -> dict:
    """Play one episode and return its record."""
    obs, _ = env.reset(seed=env_seed)
    policy.reset(rng)
    w = np.asarray(pref, dtype=float)
    done = False
    while not done:
        obs, _, term, trunc, _ = env.step(policy.act(env, obs, w))
        done = term or trunc
    return env.record(getattr(policy, "name", str(policy)), w)

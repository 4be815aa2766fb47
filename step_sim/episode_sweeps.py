"""A ``step`` spec's run at many preferences at once (:func:`play_preferences`: the
network's batched greedy evaluation on the spec's envs) and its Pareto files
(:func:`pareto_sweep`), with the item streams of :meth:`Episode.play_run
<step_sim.episodes.Episode.play_run>`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.episodes import EpisodeSpec
from step_sim.errors import ConfigError


def play_preferences(spec: EpisodeSpec, preferences, episodes: int) -> list[list[dict]]:
    """Greedy episodes ``0 .. episodes - 1`` of a ``step`` spec's run at each of
    ``preferences`` (the spec's own preference aside): records[preference][episode].

    The network of the spec's checkpoint plays them batched
    (``rl.evaluate.evaluate_network``: many envs in lockstep, one forward pass per step)
    on envs of :meth:`EpisodeSpec.env_options` with the network's EMS rows (``n_ems``);
    the item streams are those of :meth:`Episode.play_run`, shared by every preference."""
    if spec.policy != "step" or spec.physics:
        raise ConfigError(
            f"play_preferences plays a grid spec of policy 'step', not {spec.policy!r}"
            + (f" on task {spec.task!r}" if spec.physics else "")
        )
    if spec.index != 0:
        raise ConfigError(f"play_preferences plays a run from episode 0, not index {spec.index}")
    from step_sim.rl.evaluate import evaluate_network

    policy = spec.make_policy()
    options = spec.env_options(policy) | {"n_ems": policy.n_ems}
    prefs = np.asarray(preferences, np.float64)
    return evaluate_network(policy.net, options, prefs, episodes, spec.seed)


def pareto_sweep(spec: EpisodeSpec, episodes: int, out_dir, points: int = 21,
                 extra: tuple[float, ...] = ()) -> dict:  # fmt: skip
    """A ``step`` spec's Pareto sweep: ``points`` preferences spread over the simplex plus
    the w_space values ``extra`` (``rl.pareto.sweep_preferences``), ``episodes`` each
    (:func:`play_preferences`), written to ``out_dir`` by ``rl.sweep.write_sweep``
    (pareto.csv / .png, hypervolume.json with its interval, episodes.json); returns what
    hypervolume.json holds."""
    from step_sim.rl.pareto import sweep_preferences
    from step_sim.rl.policy import DEFAULT_CHECKPOINT
    from step_sim.rl.sweep import write_sweep

    if points < 2 or episodes < 1:
        raise ConfigError(f"need points >= 2, episodes >= 1; got {points}, {episodes}")
    prefs = sweep_preferences(points, extra)
    records = play_preferences(spec, prefs, episodes)
    checkpoint = Path(spec.checkpoint) if spec.checkpoint else DEFAULT_CHECKPOINT
    return write_sweep(records, prefs, out_dir, checkpoint=checkpoint, buffer=spec.k,
                       seed=spec.seed)  # fmt: skip

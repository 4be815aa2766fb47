"""Training rollouts on Ray actors: the :class:`step_sim.rl.vec_env.VecEnv` protocol with
each group of envs in an actor instead of a forked worker process.

The learner stays on the driver. An actor holds the same :class:`_EnvGroup` a forked
worker holds and answers the same commands (reset, step, teacher, get_state, set_state),
so the envs, their seeds and the order of results are those of the local VecEnv and a
training run is bit-identical with and without Ray. An actor that dies is not restarted
(its envs' state is gone mid-episode): the run stops with a one-line error and resumes
from its last checkpoint (``train --resume``), which holds every env's seed and actions.
"""

from __future__ import annotations

import numpy as np

from step_sim.distributed.cluster import connect
from step_sim.errors import SimulationError
from step_sim.rl.vec_env import VecEnv, _EnvGroup


class _GroupActor:
    """One actor's envs; ``call(cmd, *args)`` runs ``_EnvGroup.cmd``."""

    def __init__(self, env_kwargs: dict, n: int) -> None:
        import torch

        torch.set_num_threads(1)
        self.group = _EnvGroup(env_kwargs, n)

    def call(self, cmd: str, *args):
        return getattr(self.group, cmd)(*args)


class RayVecEnv(VecEnv):
    """``num_envs`` envs in ``workers`` Ray actors (one CPU each)."""

    def __init__(self, env_kwargs: dict, num_envs: int, workers: int, address: str) -> None:
        self.ray = connect(address, num_cpus=workers if address == "local" else None)
        self.num_envs = num_envs
        self.workers = max(1, min(workers, num_envs))
        bounds = np.linspace(0, num_envs, self.workers + 1).astype(int)
        self.slices = [slice(a, b) for a, b in zip(bounds[:-1], bounds[1:], strict=True)]
        actor = self.ray.remote(num_cpus=1, max_restarts=0)(_GroupActor)
        # VecEnv dispatches to remote groups whenever ``conns`` is non-empty
        self.conns = [actor.remote(env_kwargs, s.stop - s.start) for s in self.slices]
        self.procs = []

    def _call_each(self, cmd, payloads):
        refs = [a.call.remote(cmd, *p) for a, p in zip(self.conns, payloads, strict=True)]
        try:
            return self.ray.get(refs)
        except self.ray.exceptions.RayActorError as exc:
            raise SimulationError(
                f"a Ray env actor died during {cmd!r} ({type(exc).__name__}); "
                "resume the run from its last checkpoint with --resume"
            ) from None

    def close(self) -> None:
        for a in self.conns:
            self.ray.kill(a)
        self.conns = []

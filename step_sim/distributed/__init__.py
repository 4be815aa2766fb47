"""step_sim.distributed: the optional Ray backend (the only package that imports ray).

* :class:`RayRunner`: calibration trials and physics episodes as Ray tasks
  (:mod:`step_sim.parallel` picks it for ``--ray``);
* :class:`RayVecEnv`: training rollouts on Ray actors, the learner on the driver;
* :func:`connect`: ``--ray local`` (a local cluster sized to this machine) or
  ``--ray ADDRESS`` (a running cluster; docs/cluster.md).

Same seeds, same results: both backends return results in job order and run the same
code, so tables, records and checkpoints are identical with and without Ray.
"""

from step_sim.distributed.cluster import connect, import_ray, shutdown
from step_sim.distributed.runner import RayRunner


def __getattr__(name: str):
    if name == "RayVecEnv":  # imports torch through rl.vec_env: only when asked for
        from step_sim.distributed.vec_env import RayVecEnv

        return RayVecEnv
    raise AttributeError(name)


__all__ = ["RayRunner", "RayVecEnv", "connect", "import_ray", "shutdown"]

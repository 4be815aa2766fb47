"""step-sim: physics-validated robotic bin packing (grid learner + MuJoCo cell).

Importing the package registers its gymnasium environment, as gymnasium users expect::

    import gymnasium, step_sim
    env = gymnasium.make("step_sim/Packing-v0", buffer_size=5)
"""

import gymnasium

from step_sim.errors import StepSimError

__version__ = "0.1.0"

ENV_ID = "step_sim/Packing-v0"
"""The gymnasium id of :class:`step_sim.packing.env.PackingEnv` (vector reward)."""

if ENV_ID not in gymnasium.registry:
    # the passive checker would warn on every make() that the (vector) reward is not a
    # float, as for any mo-gymnasium env; tests run gymnasium's full check_env instead
    gymnasium.register(
        ENV_ID, entry_point="step_sim.packing.env:PackingEnv", disable_env_checker=True
    )

__all__ = ["ENV_ID", "StepSimError", "__version__"]

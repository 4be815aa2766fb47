"""step-sim: physics-validated robotic bin packing (grid learner + MuJoCo cell)."""

from step_sim.errors import StepSimError

__version__ = "0.1.0"
__all__ = ["StepSimError", "__version__"]

"""step_sim.rl: the STEP learner (torch; never imports mujoco).

Transformer-Select actor-critic (:mod:`networks`), preference set (:mod:`preferences`),
vector GAE (:mod:`gae`), MOPPO + BC losses (:mod:`moppo`), lookahead teacher
(:mod:`teacher`), atomic checkpoints (:mod:`checkpoint`), the config types and their
checks (:mod:`train_config`), the named experiment configs (:mod:`configs`), subprocess
env workers (:mod:`vec_env`), the training loop (:mod:`train`), the registry policy
(:mod:`policy`) and Pareto evaluation (:mod:`pareto`).
"""

from step_sim.rl.checkpoint import load_checkpoint, load_network, save_checkpoint
from step_sim.rl.configs import CONFIGS, get_config
from step_sim.rl.gae import vector_gae
from step_sim.rl.networks import StepNet, masked_distribution
from step_sim.rl.overrides import apply_overrides
from step_sim.rl.preferences import PreferenceSampler, parse_preference, preference_set
from step_sim.rl.train_config import ModelConfig, TrainConfig

__all__ = [
    "CONFIGS",
    "ModelConfig",
    "PreferenceSampler",
    "StepNet",
    "TrainConfig",
    "apply_overrides",
    "get_config",
    "load_checkpoint",
    "load_network",
    "masked_distribution",
    "parse_preference",
    "preference_set",
    "save_checkpoint",
    "vector_gae",
]

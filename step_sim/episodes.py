"""One episode, typed: what to play (:class:`EpisodeSpec`) and the objects that play it.

Commands, experiments and the physics join describe an episode by an ``EpisodeSpec``
(never an ``argparse.Namespace``). The spec is validated when it is made, so a bad value
fails in one line before any model is built, and :meth:`EpisodeSpec.build` makes the env,
the policy, the placement module and the cost model exactly once (:class:`Episode`).

Seeds (DESIGN.md, "Randomness"): episode ``index`` of a run with root seed ``seed`` draws
from the child ``SeedSequence(seed).spawn(n)[index]``, which does not depend on ``n``: its
first two children seed the item stream and the policy (as ``step-sim evaluate`` always
did), the third the physics cell. Episode 3 of a 20-episode run is episode 3 of a
5-episode run, in one process or in a pool.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.preference import DEFAULT_PREFERENCE, Preference

TOOL_VARIANTS = {"heuristic": "heuristic-tool", "contact": "contact-tool"}
"""Physics episodes plan with the tool-aware variant of the placement a policy would use
(step_sim/packing/placement_tool.py: no position where the gripper plate, lowered onto the
item's top face, meets a taller neighbour or a wall) unless ``placement`` names one."""
START_RULES = ("wilson", "fastest-mean", "no-fail")
"""How a physics action's first speed level is chosen (``bridge.setup.start_levels``); the
first, ``wilson``, is the default."""
# the learned modules need torch, so they are resolved here and not in step_sim.packing
LEARNED_PLACEMENTS = {"learned": "position", "learned-contactkey": "contact"}
PLACEMENT_CHOICES = (
    "heuristic",
    "contact",
    "heuristic-tool",
    "contact-tool",
    "cem",
    "cem-fits",
    *LEARNED_PLACEMENTS,
)


def resolve_placement(name: str):
    """A registered packing placement name, or a learned module object (lazy torch import)."""
    if name not in PLACEMENT_CHOICES:
        raise unknown_name("placement module", name, PLACEMENT_CHOICES)
    if name in LEARNED_PLACEMENTS:
        from step_sim.rl.learned_placement import LearnedPlacement

        return LearnedPlacement(key=LEARNED_PLACEMENTS[name])
    return name


def cost_model_spec(arg: str) -> str:
    """A cost model as ``make_cost_model`` reads it: any non-``assigned`` value is a table."""
    return arg if arg == "assigned" or arg.startswith("table:") else f"table:{arg}"


@dataclass(frozen=True)
class EpisodeSpec:
    """Everything that decides one episode; equal specs play identical episodes."""

    policy: str = "reorient-space"
    """Registered policy name (``step_sim.policies.POLICIES``)."""
    buffer_size: int | None = None
    """Buffer k. None: the task's k with ``task``, else 5. With a task it must equal the
    task's k (the conveyor has that many pick slots)."""
    seed: int = 0
    """Root seed of the run the episode belongs to."""
    index: int = 0
    """Which child of ``SeedSequence(seed)`` this episode is (0 for a single episode)."""
    preference: Preference = DEFAULT_PREFERENCE
    """[w_space, w_time] on the simplex; two numbers or ``'a,b'`` are read by
    ``Preference.of``."""
    cost_model: str = "assigned"
    """``assigned`` or the path of a ``step-sim.costs/1`` table (optionally ``table:PATH``)."""
    checkpoint: str | None = None
    """Checkpoint of a learned policy (``step``, ``step-search``, ``gopt-var1``)."""
    placement: str | None = None
    """Placement module; None: the policy's trained module (physics: its tool variant)."""
    simulations: int | None = None
    """MCTS simulations per decision (``mcts`` only)."""
    variable_share: float | None = None
    """Share of variable items (variability study), None = the default stream."""
    task: str | None = None
    """Physics task (``step_sim.sim.TASKS``); None = a grid-only episode."""
    max_items: int | None = None
    """Physics: stop after this many actions (None: ``bridge.setup.CELL_ITEMS``)."""
    video: Path | None = None
    """Physics: write an mp4 of the episode here (None: no rendering)."""
    start_rule: str = "wilson"
    """Physics: the first speed level of each action, one of :data:`START_RULES`."""
    cell_faces: bool = True
    """Physics: the grid masks the item-faces the cell's cups cannot hold at any speed
    (``bridge.face_filter``), in the closed loop and in its grid-only twin; False: the
    grid plans every face and the cell refuses those (the ablation)."""

    def __post_init__(self) -> None:
        from step_sim.policies import POLICIES

        if self.policy not in POLICIES:
            raise unknown_name("policy", self.policy, POLICIES)
        object.__setattr__(self, "preference", Preference.of(self.preference))
        if self.index < 0:
            raise ConfigError(f"episode index {self.index} must be >= 0")
        if self.buffer_size is not None and self.buffer_size < 1:
            raise ConfigError(f"buffer size {self.buffer_size} must be >= 1")
        if self.cost_model != "assigned":
            path = Path(self.cost_model.removeprefix("table:"))
            if not path.is_file():
                raise ConfigError(f"cost model {self.cost_model!r}: 'assigned' or a table file")
        if self.checkpoint is not None and not Path(self.checkpoint).is_file():
            raise ConfigError(f"checkpoint {self.checkpoint!r} is not a file")
        if self.placement is not None and self.placement not in PLACEMENT_CHOICES:
            raise unknown_name("placement module", self.placement, PLACEMENT_CHOICES)
        if self.simulations is not None and self.simulations < 1:
            raise ConfigError(f"simulations {self.simulations} must be >= 1")
        if self.start_rule not in START_RULES:
            raise unknown_name("start-level rule", self.start_rule, START_RULES)
        if self.task is None:
            if self.max_items is not None or self.video is not None:
                raise ConfigError("max_items and video need a physics task")
            return
        from step_sim.sim.registry import TASKS  # physics specs only: no mujoco for the grid

        if self.task not in TASKS:
            raise unknown_name("task", self.task, TASKS)
        k = TASKS[self.task].buffer_size
        if self.buffer_size not in (None, k):
            raise ConfigError(f"buffer size {self.buffer_size}: task {self.task} has k={k}")
        if self.max_items is not None and self.max_items < 1:
            raise ConfigError(f"max_items {self.max_items} must be >= 1")
        if self.video is not None and Path(self.video).suffix.lower() != ".mp4":
            raise ConfigError(f"video {str(self.video)!r} must end in .mp4")

    @property
    def physics(self) -> bool:
        return self.task is not None

    @property
    def k(self) -> int:
        """The buffer size the episode plays with."""
        if self.buffer_size is not None:
            return int(self.buffer_size)
        if self.task is None:
            return 5
        from step_sim.sim.registry import TASKS

        return TASKS[self.task].buffer_size

    def seeds(self) -> tuple[int, np.random.Generator, int]:
        """(item-stream seed, policy generator, physics seed) of this episode."""
        child = np.random.SeedSequence(self.seed, spawn_key=(self.index,))
        env_c, pol_c, phys_c = child.spawn(3)
        return (
            int(env_c.generate_state(1)[0] >> 1),
            np.random.default_rng(pol_c),
            int(phys_c.generate_state(1)[0] >> 1),
        )

    def build(self) -> Episode:
        """Env, policy, placement and cost model, each made once."""
        from step_sim.packing import FACES, PackingEnv
        from step_sim.policies import make_policy

        kwargs: dict = {"buffer_size": self.k}
        if self.checkpoint is not None:
            kwargs["checkpoint"] = self.checkpoint
        if self.simulations is not None:
            kwargs["simulations"] = self.simulations
        policy = make_policy(self.policy, **kwargs)
        name = self.placement or getattr(policy, "trained_placement", "heuristic")
        if self.physics and self.placement is None:
            name = TOOL_VARIANTS.get(name, name)
        # a policy that chooses placements itself (GOPT_var1) brings its own module
        placement = getattr(policy, "placement", None) or resolve_placement(name)
        face_filter = None
        if self.physics and self.cell_faces:
            from step_sim.bridge.face_filter import CellGripFilter

            face_filter = CellGripFilter()
        env = PackingEnv(
            buffer_size=self.k,
            cost_model=cost_model_spec(self.cost_model),
            faces=tuple(getattr(policy, "faces", FACES)),
            variable_share=self.variable_share,
            placement=placement,
            face_filter=face_filter,
        )
        if hasattr(policy, "bind"):
            policy.bind(env)
        env_seed, rng, physics_seed = self.seeds()
        return Episode(self, env, policy, self.preference.array(), env_seed, rng, physics_seed)


@dataclass
class Episode:
    """The built objects of one :class:`EpisodeSpec` (made by :meth:`EpisodeSpec.build`)."""

    spec: EpisodeSpec
    """What was built."""
    env: object
    """The grid env (``step_sim.packing.PackingEnv``), not yet reset."""
    policy: object
    """The policy (``reset(rng)`` / ``act(env, obs, w)``)."""
    preference: np.ndarray
    """[w_space, w_time] as an array."""
    env_seed: int
    """Seed of the env's item stream (``env.reset(seed=...)``)."""
    rng: np.random.Generator
    """The policy's generator."""
    physics_seed: int
    """Seed of the physics cell (``sim.load(task, seed)``)."""

    @property
    def policy_name(self) -> str:
        return getattr(self.policy, "name", self.spec.policy)

    def reset(self) -> dict:
        """Reset env and policy for the episode; returns the first observation."""
        obs, _ = self.env.reset(seed=self.env_seed)
        self.policy.reset(self.rng)
        return obs

    def play_grid(self) -> dict:
        """Play the whole episode on the grid (no physics); returns its record."""
        obs = self.reset()
        done = not bool(obs["action_mask"].any())
        while not done:
            obs, _, term, trunc, _ = self.env.step(self.policy.act(self.env, obs, self.preference))
            done = term or trunc
        rec = self.env.record(self.policy_name, self.preference)
        rec["seed_root"] = self.spec.seed
        return rec

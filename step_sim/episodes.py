"""One episode, typed: what to play (:class:`EpisodeSpec`), the objects that play it
(:class:`Episode`), its seeds, the grid play loop and the names of its records.

Commands, experiments and the physics join describe an episode by an ``EpisodeSpec``
(never an ``argparse.Namespace``). The spec is validated when it is made, so a bad value
fails in one line before any model is built, and :meth:`EpisodeSpec.build` makes the env,
the policy, the placement module and the cost model exactly once (:class:`Episode`); the
built objects play any episode of the spec's run (:meth:`Episode.play_grid`, the run's
first n with :meth:`Episode.play_run`). A ``step`` spec's run at many preferences at once
and its Pareto files are :mod:`step_sim.episode_sweeps`.
The closed loop in the physics cell is ``bridge.closed_loop.run_closed_loop(episode)``.

Seeds: episode ``index`` of a run with root ``seed`` takes
``step_sim.seeds.episode_seeds(seed, 1, index)`` (the one derivation; docs/design.md,
"Randomness"), so its records do not depend on the run's length or its workers.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from step_sim.episode_checks import LEARNED_PLACEMENTS, PLACEMENT_CHOICES, check_spec
from step_sim.errors import ConfigError, unknown_name
from step_sim.packing.costs import ASSIGNED_COSTS, CostModelSpec
from step_sim.packing.faces import FACES
from step_sim.packing.placements import tool_variant
from step_sim.packing.preference import DEFAULT_PREFERENCE, Preference
from step_sim.seeds import EpisodeSeeds, episode_seeds

DROP_FLOOR = Path(__file__).resolve().parents[1] / "assets" / "costs" / "measured_drops.json"
"""The shipped table whose ``drops.start`` block certifies, per surface and mass class, the
fastest level that drops <= 2 % of boxes (upper 95 % bound; ``calibrate --drops-for
assets/costs/measured.json --start-carries 189``): the default :attr:`EpisodeSpec.drop_floor`."""


def resolve_placement(name: str, checkpoint: str | None = None):
    """A registered packing placement name, or a learned module object (lazy torch import;
    ``checkpoint``: its network, None the shipped ``gopt_placement.pt``)."""
    if name not in PLACEMENT_CHOICES:
        raise unknown_name("placement module", name, PLACEMENT_CHOICES)
    if name in LEARNED_PLACEMENTS:
        from step_sim.rl.learned_placement import LearnedPlacement

        return LearnedPlacement(checkpoint, key=LEARNED_PLACEMENTS[name])
    if checkpoint is not None:
        raise ConfigError(f"placement {name!r} takes no checkpoint (learned modules only)")
    return name


def cost_model_spec(value) -> CostModelSpec:
    """The :class:`~step_sim.packing.costs.CostModelSpec` of a cost model's text
    (``assigned`` or a table path), as ``bridge.setup`` reads it."""
    return CostModelSpec.parse(value)


def play_grid(env, policy, preference, seeds: EpisodeSeeds, name: str | None = None) -> dict:
    """Play one episode on the grid (no physics) with ``seeds``; returns its record, the
    policy named ``name`` (default: the policy's own name)."""
    obs, _ = env.reset(seed=seeds.env)
    policy.reset(seeds.rng)
    w = np.asarray(preference, dtype=float)
    done = not bool(obs["action_mask"].any())
    while not done:
        obs, _, term, trunc, _ = env.step(policy.act(env, obs, w))
        done = term or trunc
    return env.record(name or getattr(policy, "name", str(policy)), w)


def file_sha256(path) -> str:
    """The SHA-256 (hex) of a file's bytes."""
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


def inputs_digest(inputs: dict) -> str:
    """First 10 hex digits of the SHA-256 of ``inputs`` as canonical JSON."""
    text = json.dumps(inputs, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:10]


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
    cost_model: CostModelSpec = ASSIGNED_COSTS
    """The assigned costs or a ``step-sim.costs/1`` table; its text (``assigned``, a path,
    ``table:PATH``) is read by ``CostModelSpec.parse``."""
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
    bin: str | None = None
    """The packing bin (``step_sim.bins.BINS``): ``whole`` (11 x 14 x 10, the bin's floor
    and height) or ``paper`` (the paper's 10 x 10 x 10 cube, centred). None: ``whole`` for
    a physics task, ``paper`` for a grid episode."""
    max_items: int | None = None
    """Physics: stop after this many actions (None: ``bridge.setup.CELL_ITEMS`` of the bin)."""
    video: Path | None = None
    """Physics: write an mp4 of the episode here (None: no rendering)."""
    start_rule: str = "wilson"
    """Physics: the first speed level of each action, one of :data:`~step_sim.episode_checks.START_RULES`."""
    drop_floor: Path | None = DROP_FLOOR
    """Physics: a cost table with a ``drops.start`` block (certified start levels per
    surface and mass class, measured with the load rule off): no action starts faster than
    its box's level there, nor than ``start_rule``'s (the load rule may still carry it
    slower). None: ``start_rule`` alone, as before the drop curve."""
    cell_faces: bool = True
    """Physics: the grid masks the item-faces the cell's cups cannot hold at any speed
    (``control.grip_check.CellGripFilter``), in the closed loop and in its grid-only twin;
    False: the grid plans every face and the cell refuses those (the ablation)."""
    cell_reach: bool = True
    """Physics: the grid masks the side faces the cell can grasp neither where the box
    stands on the belt nor through its staging table
    (``control.slot_reach.CellSlotReach``), in the closed loop and in its grid-only twin;
    False: the cell refuses those when the grid chooses them (the stores of whole-bin
    rounds 1-3 and paper-bin rounds up to 24)."""
    cell_creep: bool = True
    """Physics: the grid's grip filter offers an item the cell carries by no face at ladder
    speed by the faces it carries at a creep (``CellGripFilter(creep=True)``: below the
    ladder's bottom rung, down to ``control.speed.CREEP_A_TOOL``), instead of sending it
    down the reject lane on arrival; such an item goes down the lane from the belt once it
    fits nowhere. On by default since whole-bin round 7 (``physics_runs_whole_r7c``, on
    round 6's cell): the reject lane fell from 1.5 / 1.4 / 3.6 % of the boxes to 0.5 / 0.5 /
    0.9 % (contact ReorientSpace-3 / STEP-3 / TopFaceSpace-3) at -2.0 [-4.7, -0.2] / +1.1 /
    -1.0 points of their utilization; on round 4's cell (round 5) the first of those cost
    2.8. False: such an item goes down the lane on arrival (whole-bin rounds 1-4 and 6, the
    paper-bin rounds)."""
    seal_scale: float = 1.0
    """Physics: the cell's seal model is ``sim.gripper.SealModel.scaled(seal_scale)``, the
    taped and labelled seal efficiencies times this (smooth stays ideal; allowed (0, 1 /
    0.45]), for the seal sensitivity study (``experiments/seal_sensitivity.py``). The
    cell's gripper, so its pick planner's load check and load rule, and the grid's face
    mask (``CellGripFilter(seal_scale=...)``, in the closed loop and its grid-only twin)
    all read it; the planning tables (``cost_model``, ``start_rule``'s levels,
    ``drop_floor``) stay what they are. 1.0: the shipped seal; a grid spec must leave it
    so."""
    end_rule: str = "none-fits"
    """When the episode ends (``packing.end_rules.END_RULES``): ``none-fits`` or
    ``head-fits-nowhere`` (in physics the cell then closes its bin with the head box on
    the belt; the record's ``sim.closed`` names it)."""
    faces: tuple[str, ...] | None = None
    """The faces the env offers (``EnvConfig.faces``: the others are always masked, and the
    episode ends when none of these fits). None: the policy's own faces (``policy.faces``,
    every face for a policy that names none), so a policy plays until none of *its* faces
    fits. A run whose env offers other faces than the policy grasps (every face to a
    principal-face policy, as some tables were made) names them here."""
    policy_options: tuple[tuple[str, bool | int | float | str], ...] = ()
    """Further keyword arguments of the policy's factory, as sorted (name, value) pairs (a
    dict is read too), e.g. ``step-search``'s ``top`` or the key teacher's ``horizon`` and
    ``key_unit``; the fields :data:`~step_sim.episode_checks.POLICY_FIELDS` are not options. Factories ignore names
    they do not take."""
    placement_checkpoint: str | None = None
    """The network of a learned placement module (``learned``, ``learned-contactkey``);
    None: the shipped ``gopt_placement.pt``."""

    def __post_init__(self) -> None:
        check_spec(self)  # one line naming the problem, before anything is built

    @property
    def physics(self) -> bool:
        return self.task is not None

    @property
    def grid_bin(self):
        """The episode's bin (``step_sim.bins.GridBin``): :attr:`bin`, or the default of
        its kind (physics: the whole bin; grid: the paper's)."""
        from step_sim.bins import PAPER_BIN, WHOLE_BIN, grid_bin

        if self.bin is not None:
            return grid_bin(self.bin)
        return grid_bin(WHOLE_BIN if self.physics else PAPER_BIN)

    @property
    def k(self) -> int:
        """The buffer size the episode plays with."""
        if self.buffer_size is not None:
            return int(self.buffer_size)
        if self.task is None:
            return 5
        from step_sim.sim.registry import TASKS

        return TASKS[self.task].buffer_size

    def seeds(self) -> EpisodeSeeds:
        """(item-stream seed, policy generator, physics seed) of this episode."""
        return episode_seeds(self.seed, 1, self.index)[0]

    def inputs(self, placement: str, episodes: int = 1) -> dict:
        """Everything that defines the run's episodes, as plain data: files by the SHA-256
        of their bytes (a checkpoint or cost table edited in place, or two files of one
        name, are other inputs); a physics spec adds the task, the action limit and the
        cell settings. ``placement``: the built env's module name."""
        cost = "assigned"
        if not self.cost_model.assigned:
            cost = {"table_sha256": file_sha256(self.cost_model.table)}
        ckpt = checkpoint_ref(self.checkpoint)
        inputs = {
            "policy": self.policy,
            "k": int(self.k),
            "seed": int(self.seed),
            "placement": placement,
            "cost_model": cost,
            "checkpoint_sha256": None if ckpt is None else ckpt["sha256"],
            "simulations": self.simulations,
            "variable_share": self.variable_share,
            "preference": [float(w) for w in self.preference],
            "episodes": int(episodes),
        }
        if self.end_rule != "none-fits":  # absent: the names of runs before the option
            inputs["end_rule"] = self.end_rule
        if self.grid_bin.name != "paper":  # absent: the paper's bin, as every older run
            inputs["bin"] = self.grid_bin.name
        if self.faces is not None:  # likewise the fields below, when they are not defaults
            inputs["faces"] = list(self.faces)
        if self.policy_options:
            inputs["policy_options"] = dict(self.policy_options)
        if self.placement_checkpoint is not None:
            inputs["placement_checkpoint_sha256"] = file_sha256(self.placement_checkpoint)
        if self.physics:
            inputs.update(task=self.task, max_items=self.max_items, start_rule=self.start_rule,
                          cell_faces=self.cell_faces)  # fmt: skip
            if self.drop_floor is not None:
                inputs["drop_floor_sha256"] = file_sha256(self.drop_floor)
            if self.cell_reach:  # absent: the runs before the reach check
                inputs["cell_reach"] = True
            if self.seal_scale != 1.0:  # absent at the shipped seal: record names unchanged
                inputs["seal_scale"] = self.seal_scale
            if self.cell_creep:  # absent without: record names unchanged
                inputs["cell_creep"] = True
        return inputs

    def stem(self, placement: str, episodes: int = 1) -> str:
        """A record file name unique for the run's inputs (:meth:`inputs`):
        ``{policy}-k{k}-s{seed}-{hash}``, physics ``{policy}-{task}-s{seed}-{hash}-sim``."""
        digest = inputs_digest(self.inputs(placement, episodes))
        if self.physics:
            return f"{self.policy}-{self.task}-s{self.seed}-{digest}-sim"
        return f"{self.policy}-k{self.k}-s{self.seed}-{digest}"

    def build(self) -> Episode:
        """Env, policy, placement and cost model, each made once; the policy is bound to
        the env where it has a placement half (``bind``)."""
        policy = self.make_policy()
        env = self.make_env(policy)
        if hasattr(policy, "bind"):
            policy.bind(env)
        return Episode(self, env, policy, self.preference.array(), *self.seeds())

    def make_policy(self):
        """The spec's policy (``step_sim.policies.make_policy``), unbound."""
        from step_sim.policies import make_policy

        kwargs: dict = {"buffer_size": self.k, **dict(self.policy_options)}
        if self.checkpoint is not None:
            kwargs["checkpoint"] = self.checkpoint
        if self.simulations is not None:
            kwargs["simulations"] = self.simulations
        return make_policy(self.policy, **kwargs)

    def env_options(self, policy=None) -> dict:
        """The ``PackingEnv`` options of the spec's env for the built ``policy``: its faces
        and its trained placement module where the spec names none (None: every face and
        ``heuristic``); a physics spec takes the module's tool-aware variant and the cell's
        grip filter (``cell_faces``, at the cell's ``seal_scale``)."""
        name = self.placement or getattr(policy, "trained_placement", "heuristic")
        if self.physics and self.placement is None:
            # the tool-aware variant of the module the policy would use (no position where
            # the gripper plate, lowered onto the item's top face, meets a taller neighbour
            # or a wall), unless ``placement`` names one
            name = tool_variant(name)
        # a policy that chooses placements itself (GOPT_var1) brings its own module
        placement = getattr(policy, "placement", None) or resolve_placement(
            name, self.placement_checkpoint
        )
        face_filter = slot_filter = None
        if self.physics and self.cell_faces:
            from step_sim.control.grip_check import CellGripFilter

            face_filter = CellGripFilter(seal_scale=self.seal_scale, creep=self.cell_creep)
        if self.physics and self.cell_reach:
            from step_sim.control.slot_reach import CellSlotReach

            slot_filter = CellSlotReach(self.grid_bin.name, self.task, self.seal_scale)
        faces = self.faces if self.faces is not None else getattr(policy, "faces", FACES)
        grid = self.grid_bin
        return {
            "bin_size": grid.size,
            "keep_out": grid.keep_out,
            # the cell's rule, as its face and slot filters: grid-only specs keep the bin's
            # blocks open to every item, as the grid experiments were run
            "block_top_min_y": grid.block_top_min_y if self.physics else 0,
            "buffer_size": self.k,
            "cost_model": self.cost_model,
            "faces": tuple(faces),
            "variable_share": self.variable_share,
            "placement": placement,
            "face_filter": face_filter,
            "slot_filter": slot_filter,
            "end_rule": self.end_rule,
        }

    def make_env(self, policy=None):
        """The spec's grid env (``step_sim.packing.PackingEnv``, not yet reset) for
        ``policy`` (:meth:`env_options`); :meth:`build` makes env and policy together."""
        from step_sim.packing import PackingEnv

        return PackingEnv(**self.env_options(policy))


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

    def play_grid(self, seeds: EpisodeSeeds | None = None) -> dict:
        """Play the episode on the grid (no physics); returns its record, which names the
        run's root seed. ``seeds``: another episode of the run (:func:`episode_seeds`),
        played by the same env and policy; its record names no root seed."""
        if seeds is not None:
            return play_grid(self.env, self.policy, self.preference, seeds, self.policy_name)
        own = EpisodeSeeds(self.env_seed, self.rng, self.physics_seed)
        rec = play_grid(self.env, self.policy, self.preference, own, self.policy_name)
        rec["seed_root"] = self.spec.seed
        return rec

    def play_run(self, episodes: int, on_episode=None) -> list[dict]:
        """The records of episodes ``index`` .. ``index + episodes - 1`` of the spec's run
        (root ``spec.seed``), played on the grid by these objects one after the other, as
        ``step-sim evaluate`` plays them (their records name no root seed);
        ``on_episode(record)`` is called after each (a command's progress bar)."""
        records = []
        for s in episode_seeds(self.spec.seed, episodes, self.spec.index):
            records.append(self.play_grid(s))
            if on_episode is not None:
                on_episode(records[-1])
        return records

"""The semi-online packing env: pick an item-face from a k-item buffer, get a 2-D reward.

Registered as ``step_sim/Packing-v0``. Observation (all float32 except int8 masks)::

    ems          (n_ems, 6)  x1,y1,z1,x2,y2,z2 in cells, zero padded, sorted (z, y, x)
    ems_mask     (n_ems,)    1 where a real EMS
    item_faces   (5k, 7)     placed size sx,sy,sz (after rotation), proposed FLB x,y,z,
                             rotated flag; -1 position where nothing fits, zeros if no item
    time_costs   (5k, 1)     time cost in cost-model units (raw, not divided by scale)
    action_mask  (5k,)       1 where that item-face fits and the face is allowed
    item_mask    (5k,)       1 where the buffer slot holds an item

Action ``a = slot * 5 + FACES.index(face)`` (:mod:`step_sim.packing.actions`). Reward
``[volume / bin volume, -time_cost / cost_model.scale]`` (a vector, as mo-gymnasium
expects; ``reward_space`` describes it). The buffer keeps arrival order: the picked item
leaves, the next item of the stream joins at the end (unless the config's ``face_filter``
sends it down the reject lane, :mod:`step_sim.packing.env_lane`); an item that fits
nowhere stays (unless the filter offers it only as a last resort). The episode terminates by its ``EnvConfig.end_rule``
(:mod:`step_sim.packing.end_rules`); it truncates after ``max_steps`` placements. A masked
or out of range action raises InvalidActionError. ``action_space.sample()`` without a mask
draws among the currently valid actions.

Beyond gymnasium's reset / step, the env's state takes the edits of a caller that executes
placements elsewhere (the closed loop in physics): :meth:`PackingEnv.withdraw_last`,
:meth:`~PackingEnv.obstruct`, :meth:`~PackingEnv.forbid` and :meth:`~PackingEnv.divert`;
search copies it with :meth:`~PackingEnv.snapshot` / :meth:`~PackingEnv.restore`; and
:meth:`~PackingEnv.record` writes the episode's ``step-sim.episode/1`` record.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import gymnasium
import numpy as np
from gymnasium import spaces

from step_sim.errors import InvalidActionError
from step_sim.packing.actions import ActionCosts, MaskedDiscrete, propose_generic
from step_sim.packing.bin import BinState
from step_sim.packing.block_tops import block_tops
from step_sim.packing.candidate_features import observed_features
from step_sim.packing.costs import make_cost_model
from step_sim.packing.end_rules import closed_on_head, episode_over
from step_sim.packing.env_config import EnvConfig, checked_config
from step_sim.packing.env_edits import ExecutionEdits
from step_sim.packing.env_lane import RejectLane
from step_sim.packing.env_record import Placement, episode_record
from step_sim.packing.faces import FACES, N_FACES
from step_sim.packing.items import Item, ItemSampler, episode_sampler
from step_sim.packing.observation import observation, observation_space
from step_sim.packing.placement import NO_PROPOSAL, HeuristicPlacement, Proposal
from step_sim.packing.placements import make_placement

__all__ = ["EnvConfig", "PackingEnv", "Placement"]


@dataclass
class _State:
    """Everything a step mutates (what snapshot/restore saves)."""

    bin: BinState
    buffer: list[Item]
    items: list[Item] = field(default_factory=list)
    placements: list[Placement] = field(default_factory=list)
    total_time: float = 0.0


class PackingEnv(ExecutionEdits, RejectLane, gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, config: EnvConfig | None = None, **overrides) -> None:
        self.config = cfg = checked_config(config or EnvConfig(), overrides)
        self.cost_model = make_cost_model(cfg.cost_model)
        self.placement = make_placement(cfg.placement)
        # the keep-out blocks' tops, where config.block_top_min_y applies (none: no rule)
        self._block_tops = block_tops(cfg.keep_out) if cfg.block_top_min_y else []
        ItemSampler(cfg.item_low, cfg.item_high, cfg.variable_share, bin_size=cfg.bin_size)
        self.max_steps = cfg.max_steps or int(np.prod(cfg.bin_size))
        self.k = int(cfg.buffer_size)
        self.n_actions = self.k * N_FACES
        self._allowed = np.array([f in cfg.faces for f in FACES] * self.k, dtype=bool)
        fast = getattr(self.placement, "propose_array", None)
        self._propose = fast or functools.partial(propose_generic, self.placement)
        # the built-in modules' proposals are feasible by construction (property-tested)
        self._trusted = isinstance(self.placement, HeuristicPlacement)
        self._action_costs = ActionCosts(self.cost_model)
        self._info: dict[tuple[int, int, int], list[tuple[int, int, int]]] = {}
        n = self.n_actions
        self.observation_space = observation_space(cfg, n)
        self._mask: np.ndarray | None = None
        self.action_space = MaskedDiscrete(n, self)
        self.reward_space = spaces.Box(
            np.array([0.0, -np.inf], np.float32), np.array([1.0, 0.0], np.float32), (2,), np.float32
        )
        self.seed_value: int | None = None
        self._state: _State | None = None
        self._sampler: ItemSampler | None = None
        self._rows = np.zeros((n, 7), np.float32)
        self._keys = np.full(n, NO_PROPOSAL, np.int64)
        self._costs = np.zeros(n)
        self._withdrawn: list[dict] = []
        self._obstacles: list[dict] = []
        self._forbidden: set[tuple[int, str]] = set()
        self._excluded: dict[int, set[tuple[int, int, int, int]]] = {}

    # ---- public state ----------------------------------------------------------------
    @property
    def bin(self) -> BinState:
        return self._state.bin

    @property
    def buffer(self) -> list[Item]:
        return self._state.buffer

    @property
    def placements(self) -> list[Placement]:
        return self._state.placements

    @property
    def total_time(self) -> float:
        return self._state.total_time

    @property
    def items(self) -> list[Item]:
        """Every item the stream has drawn this episode (the buffer's, placed, removed)."""
        return self._state.items

    @property
    def sampler(self) -> ItemSampler:
        return self._sampler

    def proposal(self, action: int) -> Proposal | None:
        """The placement the module proposes for an action (None if masked)."""
        if not self._mask[action]:
            return None
        r = self._rows[action]
        return Proposal(
            position=(int(r[3]), int(r[4]), int(r[5])),
            rotated=bool(r[6]),
            size=(int(r[0]), int(r[1]), int(r[2])),
            key=int(self._keys[action]),
        )

    def face_features_of(self, obs: dict) -> np.ndarray:
        """The ``face_features`` observation of ``obs``'s item-faces and action mask on this
        env's bin and proposal keys (the margin is zero unless the placement's key is a
        score)."""
        return observed_features(
            self._state.bin.heightmap, obs["item_faces"], obs["action_mask"], self._keys,
            N_FACES, getattr(self.placement, "key_is_score", False),
        )  # fmt: skip

    @property
    def proposal_keys(self) -> np.ndarray:
        """Per action, the placement module's score of its proposal (int64 max if masked)."""
        return self._keys.copy()

    def swap_sampler(self, sampler: ItemSampler) -> ItemSampler:
        """Replace the item stream (search uses a private one); returns the old sampler."""
        old, self._sampler = self._sampler, sampler
        return old

    def time_cost(self, action: int) -> float:
        return float(self._costs[action])

    @property
    def action_mask(self) -> np.ndarray:
        return self._mask.copy()

    def ended(self) -> bool:
        """Whether the episode is over by the config's end rule
        (:func:`~step_sim.packing.end_rules.episode_over` on the current mask)."""
        return episode_over(self.config.end_rule, self._mask)

    def closed_on_head(self) -> int | None:
        """The head item's id where the end rule ends the episode on it alone (the bin is
        closed with it at the head of the conveyor,
        :func:`~step_sim.packing.end_rules.closed_on_head`), else None."""
        if not closed_on_head(self.config.end_rule, self._mask):
            return None
        return int(self._state.buffer[0].id)

    # ---- gymnasium API -----------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is None:  # derive one from the env's generator, so the record can name it
            seed = int(self.np_random.integers(2**31 - 1))
        self.seed_value = int(seed)
        cfg = self.config
        self._sampler = episode_sampler(
            self.seed_value, cfg.item_low, cfg.item_high, cfg.variable_share, cfg.bin_size
        )
        self._state = _State(bin=BinState(cfg.bin_size), buffer=[])
        for lo, hi in cfg.keep_out:
            self._state.bin.block(lo, hi)
        self._withdrawn = []
        self._obstacles = []
        self._forbidden = set()
        self._excluded = {}
        for _ in range(self.k):
            self._draw()
        self._refresh()
        return self._obs(), {"utilization": 0.0}

    def step(self, action):
        if self._state is None:
            raise InvalidActionError("call reset() before step()")
        pl, reward, terminated, truncated = self._apply(self._check_action(action))
        info = {
            "placement": pl,
            "utilization": self._state.bin.utilization,
            "time_cost": pl.time_cost,
        }
        return self._obs(), reward, terminated, truncated, info

    def step_fast(self, action: int) -> tuple[np.ndarray, bool]:
        """:meth:`step` without building the observation (for search): (reward, done)."""
        _, reward, terminated, truncated = self._apply(self._check_action(action))
        return reward, terminated or truncated

    def _apply(self, a: int):
        st = self._state
        slot, fi = divmod(a, N_FACES)
        item, face = st.buffer[slot], FACES[fi]
        r = self._rows[a]
        size = (int(r[0]), int(r[1]), int(r[2]))
        pos = (int(r[3]), int(r[4]), int(r[5]))
        cost = float(self._costs[a])
        st.bin.place(size, pos, check=not self._trusted)
        pl = Placement(item.id, face, bool(r[6]), pos, size, cost)
        st.placements.append(pl)
        st.total_time += cost
        del st.buffer[slot]
        self._draw()
        self._refresh()
        reward = np.array(
            [size[0] * size[1] * size[2] / st.bin.volume, -cost / self.cost_model.scale],
            dtype=np.float32,
        )
        terminated = self.ended()
        truncated = (not terminated) and len(st.placements) >= self.max_steps
        return pl, reward, terminated, truncated

    # ---- search support ------------------------------------------------------------------
    def snapshot(self) -> tuple:
        """Cheap copy of the episode state; :meth:`restore` returns to it (reusable)."""
        st = self._state
        return (
            st.bin.copy(),
            list(st.buffer),
            len(st.items),
            len(st.placements),
            st.total_time,
            self._sampler.copy(),
            self._rows,
            self._keys,
            self._mask,
            self._costs,
            self._item_mask,
            len(self._withdrawn),
        )

    def restore(self, snap: tuple) -> None:
        b, buf, n_items, n_pl, total, sampler, rows, keys, mask, costs, imask, n_out = snap
        st = self._state
        del self._withdrawn[n_out:]  # items a face filter diverted as they arrived
        st.bin = b.copy()
        st.buffer = list(buf)
        del st.items[n_items:]
        del st.placements[n_pl:]
        st.total_time = total
        self._sampler = sampler.copy()
        self._rows, self._keys, self._mask, self._costs, self._item_mask = (
            rows,
            keys,
            mask,
            costs,
            imask,
        )

    # ---- records -------------------------------------------------------------------------
    def record(self, policy: str, preference) -> dict:
        """The ``step-sim.episode/1`` record of the episode so far
        (:func:`~step_sim.packing.env_record.episode_record`)."""
        return episode_record(self, policy, preference)

    # ---- internals -----------------------------------------------------------------------
    def _check_action(self, action) -> int:
        try:
            a = int(action)
        except (TypeError, ValueError):
            raise InvalidActionError(f"action {action!r} is not an integer") from None
        if a != action or not 0 <= a < self.n_actions:
            raise InvalidActionError(f"action {action!r} out of range 0..{self.n_actions - 1}")
        if not self._mask[a]:
            slot, fi = divmod(a, N_FACES)
            if slot >= len(self._state.buffer):
                why = f"buffer slot {slot} is empty"
            elif FACES[fi] not in self.config.faces:
                why = f"face {FACES[fi]!r} is not allowed (allowed: {', '.join(self.config.faces)})"
            else:
                it = self._state.buffer[slot]
                why = f"item {it.id} {it.dims} does not fit by face {FACES[fi]!r}"
            valid = np.flatnonzero(self._mask).tolist()
            raise InvalidActionError(f"action {a} is masked: {why}; valid actions: {valid}")
        return a

    def _refresh(self) -> None:
        """Proposals, costs and mask for every item-face (one proposal per distinct size)."""
        st = self._state
        n = self.n_actions
        uidx = np.full(n, -1, dtype=np.int64)
        sizes: list[tuple[int, int, int]] = []
        index: dict[tuple[int, int, int], int] = {}
        a = 0
        for item in st.buffer:
            for size in self._info[item.dims]:
                u = index.get(size)
                if u is None:
                    u = index[size] = len(sizes)
                    sizes.append(size)
                uidx[a] = u
                a += 1
        rows_u, keys_u = self._propose(st.bin, sizes)
        # a zero row / NONE key last, picked by empty slots (uidx -1)
        rows_u = np.vstack([rows_u, np.zeros((1, 7), np.int64)])
        keys_u = np.append(keys_u, NO_PROPOSAL)
        rows = rows_u[uidx].astype(np.float32)
        keys = keys_u[uidx]
        if self._excluded or self._block_tops:
            self._keep_off_spots(rows, keys)
        present = uidx >= 0
        mask = present & self._allowed & (keys != NO_PROPOSAL)
        reach = self.config.slot_filter
        if self._forbidden or self.config.face_filter is not None or reach is not None:
            for slot, item in enumerate(st.buffer):
                ok = self.cell_faces(item)
                if reach is not None:
                    ok = reach.allowed_at(item, slot, ok)
                for fi, face in enumerate(FACES):
                    if (item.id, face) in self._forbidden or face not in ok:
                        mask[slot * N_FACES + fi] = False
        if self.config.face_filter is not None and self._divert_stuck(keys):
            return  # the buffer changed: _divert_stuck refreshed it
        keys[~mask] = NO_PROPOSAL
        costs = self._action_costs(st.buffer, rows, present)
        self._rows, self._keys, self._mask, self._costs = rows, keys, mask, costs
        self._item_mask = present.astype(np.int8)

    def _ems_rows(self, n: int) -> np.ndarray:
        return self._state.bin.ems(n)

    def _obs(self) -> dict:
        obs = observation(
            self.config, self._ems_rows(self.config.n_ems), self._rows, self._costs,
            self._mask, self._item_mask,
        )  # fmt: skip
        if self.config.face_features:
            obs["face_features"] = self.face_features_of(obs)
        return obs

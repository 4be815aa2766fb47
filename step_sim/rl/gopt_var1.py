"""GOPT_var1: one GOPT-style network choosing the face and the placement jointly.

The paper's GOPT variant: one item (buffer 1), the three principal faces (top / front /
left) x 2 in-plane rotations, space reward only. The network (:class:`GoptNet` with
``faces=3``) scores every (face, EMS corner, rotation) candidate of the item at once; the
action is the joint argmax.

It plugs into the item-face env in two halves: :class:`Var1Placement` is the env's
placement module; it reads the buffer's items (bound to the env by
:meth:`GoptVar1Policy.bind`), runs the joint network once per item, and proposes for each
face its best candidate with ``key`` = the rank of that candidate's logit among all (lower
= higher logit). :class:`GoptVar1Policy` then picks the valid item-face with the lowest
key, which is the joint argmax. Build the pair with :func:`make_var1_env`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing.bin import BinState
from step_sim.packing.env import EnvConfig, PackingEnv
from step_sim.packing.faces import FACES, N_FACES, PRINCIPAL_FACES, placed_size
from step_sim.packing.placement import NO_PROPOSAL, HeuristicPlacement
from step_sim.rl.gopt_env import N_SLOTS, candidates, stack_candidates
from step_sim.rl.learned_placement import batch, load_gopt

DEFAULT_CHECKPOINT = Path(__file__).resolve().parents[2] / "assets/checkpoints/gopt_var1.pt"


class Var1Placement:
    """The placement half of GOPT_var1 (see module docstring)."""

    name = "gopt-var1"

    def __init__(self, checkpoint: str | Path | None = None, threads: int = 1) -> None:
        torch.set_num_threads(threads)
        self.checkpoint = Path(checkpoint) if checkpoint else DEFAULT_CHECKPOINT
        self.net, _ = load_gopt(self.checkpoint, faces=len(PRINCIPAL_FACES))
        self.env: PackingEnv | None = None
        self.fallback = HeuristicPlacement()
        self.fallbacks = 0
        """Proposals taken from the heuristic (no EMS-corner candidate of that face fits)."""

    def propose(self, bin: BinState, size):
        raise ConfigError("gopt-var1 proposes for a bound env's items only (propose_array)")

    def propose_array(self, bin: BinState, sizes) -> tuple[np.ndarray, np.ndarray]:
        if self.env is None:
            raise ConfigError("gopt-var1 placement is not bound to an env: use make_var1_env")
        found: dict[tuple, tuple[tuple, float]] = {}  # size -> (row, logit)
        n_ems = self.net.cfg.n_ems
        items = [tuple(int(d) for d in it.dims) for it in self.env.buffer]
        cands = [
            stack_candidates([candidates(bin, placed_size(d, f), n_ems) for f in PRINCIPAL_FACES])
            for d in items
        ]
        if cands:
            with torch.inference_mode():
                logits = self.net(*batch(cands))[0].numpy()
            for d, c, lg in zip(items, cands, logits, strict=True):
                lg = lg.reshape(n_ems, len(PRINCIPAL_FACES), N_SLOTS)
                for fi, face in enumerate(PRINCIPAL_FACES):
                    flat = lg[:, fi].ravel()
                    a = int(flat.argmax())
                    size = placed_size(d, face)
                    if size in found or flat[a] <= -1e8:  # masked: nothing feasible
                        continue
                    e, k = divmod(a, N_SLOTS)
                    row = (*c.sizes[2 * fi + k % 2], *c.positions[e, fi * N_SLOTS + k], k % 2)
                    found[size] = (tuple(int(v) for v in row), float(flat[a]))
        order = sorted(found, key=lambda s: -found[s][1])
        rank = {s: i for i, s in enumerate(order)}
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        rows = np.zeros((len(s), 7), np.int64)
        keys = np.full(len(s), NO_PROPOSAL, np.int64)
        for u, size in enumerate(map(tuple, s.tolist())):
            if size in found:
                rows[u], keys[u] = found[size][0], rank[size]
                continue
            frow, fkey = self.fallback.propose_array(bin, [size])
            rows[u] = frow[0]
            if fkey[0] != NO_PROPOSAL:  # after every learned proposal
                keys[u] = len(found) + int(fkey[0])
                self.fallbacks += 1
        return rows, keys


class GoptVar1Policy:
    """The policy half of GOPT_var1: the valid principal item-face with the lowest key."""

    name = "gopt-var1"
    faces = PRINCIPAL_FACES

    def __init__(self, checkpoint: str | Path | None = None, **_: object) -> None:
        self.placement = Var1Placement(checkpoint)

    def bind(self, env: PackingEnv) -> None:
        """Attach to an env built with ``placement=self.placement`` (before its reset)."""
        if env.unwrapped.placement is not self.placement:
            raise ConfigError(
                "gopt-var1 needs an env built with placement=policy.placement "
                "(use step_sim.rl.gopt_var1.make_var1_env)"
            )
        self.placement.env = env.unwrapped

    def reset(self, rng: np.random.Generator) -> None:
        pass

    def act(self, env, obs: dict, preference=None) -> int:
        if self.placement.env is not env.unwrapped:
            self.bind(env)  # raises unless env uses this policy's placement
        e = env.unwrapped
        mask = np.asarray(obs["action_mask"]) != 0
        own = np.array([f in self.faces for f in FACES] * (len(mask) // N_FACES))
        valid = np.flatnonzero(mask & own)
        if valid.size == 0:
            raise InvalidActionError("no valid action: the episode is over")
        keys = e.proposal_keys[valid]
        return int(valid[np.argmin(keys)])


def make_var1_env(
    policy: GoptVar1Policy, config: EnvConfig | None = None, **overrides
) -> PackingEnv:
    """A buffer-1, principal-faces env wired to ``policy``'s placement half."""
    overrides = {"buffer_size": 1, "faces": PRINCIPAL_FACES, **overrides}
    env = PackingEnv(config, placement=policy.placement, **overrides)
    policy.bind(env)
    return env

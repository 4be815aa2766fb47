"""Monte Carlo tree search over item-face actions, scalarized by a preference.

Each decision runs ``simulations`` (default 50, as in the paper's MCTS-5) simulations from
the current state (``env.snapshot`` / ``env.restore``): UCT selection down the tree,
expansion of one untried action, then a rollout of at most ``horizon`` steps with the
default policy (uniform over valid actions). A simulation's return is the sum of the
scalarized step rewards ``w . [volume gain, -time / scale]``, with ``w`` the preference.
The chosen action is the root child visited most (ties: higher mean return).

The future is not revealed to the search: while simulating, the env's item sampler draws
from the policy's own generator, so each simulation sees a different plausible stream
(open-loop tree over action indices; an action that is masked in a simulation's state
ends that simulation there). The real stream is restored before acting.
UCT values are min-max normalized over the returns seen in this search.
"""

from __future__ import annotations

import math

import numpy as np

from step_sim.errors import ConfigError, InvalidActionError
from step_sim.packing.faces import FACES
from step_sim.packing.preference import DEFAULT_PREFERENCE


class _Node:
    __slots__ = ("children", "n", "total", "untried")

    def __init__(self, valid: list[int]) -> None:
        self.children: dict[int, _Node] = {}
        self.n = 0
        self.total = 0.0
        self.untried = valid


class MCTSPolicy:
    """UCT search with random rollouts (see module docstring)."""

    name = "mcts"
    faces = FACES

    def __init__(
        self, simulations: int | None = 50, horizon: int = 10, c: float = 1.0, **_: object
    ) -> None:
        simulations = 50 if simulations is None else int(simulations)
        if simulations < 1 or horizon < 0 or c < 0:
            raise ConfigError(
                f"mcts needs simulations >= 1, horizon >= 0, c >= 0; got {simulations}, {horizon}, {c}"
            )
        self.simulations, self.horizon, self.c = simulations, int(horizon), float(c)
        self.rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng

    def act(self, env, obs: dict, preference=None) -> int:
        env = env.unwrapped  # search needs the env itself, not a gymnasium wrapper
        w = np.array(DEFAULT_PREFERENCE if preference is None else preference, dtype=float)
        valid = np.flatnonzero(np.asarray(obs["action_mask"])).tolist()
        if not valid:
            raise InvalidActionError("mcts: no valid action (the episode is over)")
        if len(valid) == 1:
            return int(valid[0])
        root = _Node(list(valid))
        snap = env.snapshot()
        # simulations draw future items from a private stream, never the real one
        private = env.sampler.copy(rng=self.rng)
        lo, hi = math.inf, -math.inf
        self._lo, self._span = 0.0, 1.0
        try:
            for _ in range(self.simulations):
                env.restore(snap)
                env.swap_sampler(private)
                ret = self._simulate(env, root, w)
                lo, hi = min(lo, ret), max(hi, ret)
                self._lo, self._span = lo, max(hi - lo, 1e-9)
        finally:
            env.restore(snap)
        best = max(root.children.items(), key=lambda kv: (kv[1].n, kv[1].total / kv[1].n))
        return int(best[0])

    def _simulate(self, env, root: _Node, w: np.ndarray) -> float:
        node, path, ret, done = root, [root], 0.0, False
        while not done:
            if node.untried:
                a = node.untried.pop(int(self.rng.integers(len(node.untried))))
                if not env._mask[a]:
                    break
                r, done = env.step_fast(a)
                ret += float(w @ r)
                child = _Node([] if done else np.flatnonzero(env._mask).tolist())
                node.children[a] = child
                path.append(child)
                break
            if not node.children:
                break
            a, node = self._select(node)
            if not env._mask[a]:
                break
            r, done = env.step_fast(a)
            ret += float(w @ r)
            path.append(node)
        for _ in range(self.horizon):
            if done:
                break
            valid = np.flatnonzero(env._mask)
            r, done = env.step_fast(int(valid[self.rng.integers(len(valid))]))
            ret += float(w @ r)
        for n in path:
            n.n += 1
            n.total += ret
        return ret

    def _select(self, node: _Node) -> tuple[int, _Node]:
        log_n = math.log(max(node.n, 1))
        lo, span = self._lo, self._span

        def ucb(item):
            ch = item[1]
            q = (ch.total / ch.n - lo) / span
            return q + self.c * math.sqrt(log_n / ch.n)

        return max(node.children.items(), key=ucb)

"""The learned placement module (``learned``): a trained :class:`GoptNet` behind the
packing core's PlacementModule protocol (numpy in, numpy out; torch only inside).

For each asked size it builds the EMS-corner x rotation candidates
(:func:`~step_sim.rl.gopt_env.candidates`), scores them in one batched forward pass and
takes the argmax over the feasible ones (deterministic). Its proposals' ``key`` is the
position's ``(z, x, y)`` rank (``key="position"``, the heuristic module's encoding), so
policies that compare item-faces by key (the space baselines) prefer the lowest placement;
``key="contact"`` scores the chosen position with the ``contact`` module's score instead
(hollow cells, then side contact), so those policies pick the face that wastes least. The
key never changes where an item goes, only which item-face a key-comparing policy picks.

If no EMS corner is feasible for a size although some other position is (rare: the
candidates are a subset of the heuristic's scan), it falls back to the ``heuristic``
module's proposal when ``fallback`` is set, and counts it in ``fallbacks``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from step_sim.errors import CheckpointError, unknown_name
from step_sim.packing.bin import BinState
from step_sim.packing.env import EnvConfig, PackingEnv
from step_sim.packing.placement import NO_PROPOSAL, HeuristicPlacement, Proposal, contact_score
from step_sim.rl.checkpoint import load_checkpoint, save_checkpoint
from step_sim.rl.gopt import GoptConfig, GoptNet
from step_sim.rl.gopt_env import N_SLOTS, Candidates, candidates

KIND = "gopt-placement"
KEYS = ("position", "contact")
DEFAULT_CHECKPOINT = Path(__file__).resolve().parents[2] / "assets/checkpoints/gopt_placement.pt"


def save_gopt(path, net: GoptNet, **extra) -> Path:
    """Atomically write a placement checkpoint (model + config + ``extra``)."""
    return save_checkpoint(
        path, {"kind": KIND, "model": net.state_dict(), "config": net.cfg.to_dict(), **extra}
    )


def load_gopt(path, faces: int = 1) -> tuple[GoptNet, dict]:
    """(network in eval mode, checkpoint dict); CheckpointError if corrupt or mismatched."""
    data = load_checkpoint(path)
    if data.get("kind") != KIND:
        raise CheckpointError(f"checkpoint {str(path)!r} is a {data.get('kind')!r}, not {KIND!r}")
    try:
        net = GoptNet(GoptConfig(**data["config"]))
        net.load_state_dict(data["model"])
        if net.cfg.faces != faces:
            raise CheckpointError(
                f"checkpoint {str(path)!r} scores {net.cfg.faces} faces jointly; expected {faces}"
            )
    except (TypeError, RuntimeError, KeyError) as exc:
        raise CheckpointError(f"checkpoint {str(path)!r} does not match GoptNet: {exc}") from exc
    return net.eval(), data


def batch(cands: list[Candidates]) -> tuple[torch.Tensor, ...]:
    """Stack candidates into the network's input tensors."""
    return (
        torch.from_numpy(np.stack([c.ems for c in cands])),
        torch.from_numpy(np.stack([c.ems_mask for c in cands])),
        torch.from_numpy(np.stack([c.items for c in cands])),
        torch.from_numpy(np.stack([c.feasible for c in cands])),
    )


class LearnedPlacement:
    """PlacementModule backed by a GOPT-like network checkpoint (see module docstring)."""

    name = "learned"

    def __init__(
        self,
        checkpoint: str | Path | None = None,
        fallback: bool = True,
        threads: int = 1,
        key: str = "position",
    ) -> None:
        if key not in KEYS:
            raise unknown_name("learned placement key", key, KEYS)
        self.key = key
        """How proposals are scored for policies that compare them (see module docstring)."""
        if key != "position":
            self.name = f"learned-{key}key"
        torch.set_num_threads(threads)
        self.checkpoint = Path(checkpoint) if checkpoint else DEFAULT_CHECKPOINT
        self.net, _ = load_gopt(self.checkpoint)
        self.n_ems = self.net.cfg.n_ems
        self.fallback = HeuristicPlacement() if fallback else None
        self.fallbacks = 0
        """How many proposals came from the heuristic fallback."""

    def propose(self, bin: BinState, size: tuple[int, int, int]) -> Proposal | None:
        rows, keys = self.propose_array(bin, [tuple(size)])
        if keys[0] == NO_PROPOSAL:
            return None
        r = rows[0]
        return Proposal(
            (int(r[3]), int(r[4]), int(r[5])), bool(r[6]), tuple(r[:3].tolist()), int(keys[0])
        )

    def propose_array(self, bin: BinState, sizes) -> tuple[np.ndarray, np.ndarray]:
        """Rows ``sx,sy,sz,x,y,z,rotated`` and keys, as ``HeuristicPlacement.propose_array``."""
        s = np.asarray(sizes, dtype=np.int64).reshape(-1, 3)
        n = len(s)
        rows = np.zeros((n, 7), np.int64)
        keys = np.full(n, NO_PROPOSAL, np.int64)
        if n == 0:
            return rows, keys
        cands = [candidates(bin, tuple(sz), self.n_ems) for sz in s]
        live = [u for u, c in enumerate(cands) if c.feasible.any()]
        L, W, _ = bin.size
        if live:
            with torch.inference_mode():
                logits, _ = self.net(*batch([cands[u] for u in live]))
            best = logits.argmax(dim=1).numpy()
            for u, a in zip(live, best.tolist(), strict=True):
                e, k = divmod(a, N_SLOTS)
                c, r = cands[u], k % 2
                x, y, z = (int(v) for v in c.positions[e, k])
                rows[u] = (*c.sizes[r], x, y, z, r)
                if self.key == "contact":
                    keys[u] = contact_score(bin.heightmap, bin.size[2], rows[u, :3], (x, y, z))
                else:
                    keys[u] = (z * L + x) * W + y
        dead = [u for u in range(n) if keys[u] == NO_PROPOSAL]
        if dead and self.fallback is not None:
            frows, fkeys = self.fallback.propose_array(bin, s[dead])
            for j, u in enumerate(dead):
                if fkeys[j] != NO_PROPOSAL:
                    rows[u], keys[u] = frows[j], fkeys[j]
                    self.fallbacks += 1
        for u in range(n):
            if keys[u] == NO_PROPOSAL:
                rows[u] = (*s[u], -1, -1, -1, 0)
        return rows, keys


def make_env_with_learned_placement(
    checkpoint: str | Path | None = None, config: EnvConfig | None = None, **overrides
) -> PackingEnv:
    """A :class:`PackingEnv` whose placement module is :class:`LearnedPlacement`."""
    return PackingEnv(config, placement=LearnedPlacement(checkpoint), **overrides)

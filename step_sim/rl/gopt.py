"""GOPT-like placement network: item x EMS attention scoring EMS-corner x rotation candidates.

After Heng et al. 2024 (GOPT, "generalizable online 3D bin packing via transformer-based
deep RL"): EMS tokens and item tokens are embedded by MLPs, mixed by blocks of
self-attention within each set and cross-attention between them, and the actor's logit of
candidate (EMS e, rotation r) is the scaled dot product of the EMS embedding and the
rotation's item embedding. Here the item tokens are the item's two in-plane rotations, so
with one query projection per EMS corner the logits form an (n_ems, 4 corners, 2) grid
(see :mod:`step_sim.rl.gopt_env` for why four corners); infeasible candidates are masked before the softmax.
The critic pools both sets and outputs one value (volume return).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from torch import nn

from step_sim.rl.gopt_env import ITEM_FEATURES, N_SLOTS, SLOT_FEATURES

NEG = -1e9


@dataclass
class GoptConfig:
    """Size of :class:`GoptNet`."""

    d: int = 48
    """Embedding width."""
    blocks: int = 2
    """Attention blocks."""
    heads: int = 4
    """Attention heads per layer."""
    n_ems: int = 80
    """EMS tokens (candidates = 8 x n_ems per face)."""
    faces: int = 1
    """Item faces scored jointly: 1 for the placement module, 3 for GOPT_var1."""

    def to_dict(self) -> dict:
        return asdict(self)


def _mlp(i: int, d: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(i, d), nn.ReLU(), nn.Linear(d, d))


class _Block(nn.Module):
    """EMS self-attention, item self-attention, cross-attention both ways, FFN; post-LN."""

    def __init__(self, d: int, heads: int) -> None:
        super().__init__()
        att = lambda: nn.MultiheadAttention(d, heads, batch_first=True)  # noqa: E731
        self.ems_self, self.item_self, self.e2i, self.i2e = att(), att(), att(), att()
        self.ffn_e = nn.Sequential(nn.Linear(d, 2 * d), nn.ReLU(), nn.Linear(2 * d, d))
        self.ffn_i = nn.Sequential(nn.Linear(d, 2 * d), nn.ReLU(), nn.Linear(2 * d, d))
        self.ln = nn.ModuleList(nn.LayerNorm(d) for _ in range(6))

    def forward(self, e, i, pad):
        # pad: True where an EMS slot is empty (key padding mask)
        e = self.ln[0](e + self.ems_self(e, e, e, key_padding_mask=pad, need_weights=False)[0])
        i = self.ln[1](i + self.item_self(i, i, i, need_weights=False)[0])
        e2 = self.ln[2](e + self.i2e(e, i, i, need_weights=False)[0])  # EMS attend to items
        i2 = self.ln[3](i + self.e2i(i, e, e, key_padding_mask=pad, need_weights=False)[0])
        return self.ln[4](e2 + self.ffn_e(e2)), self.ln[5](i2 + self.ffn_i(i2))


class GoptNet(nn.Module):
    """Actor-critic over candidates; see the module docstring."""

    def __init__(self, cfg: GoptConfig | None = None) -> None:
        super().__init__()
        self.cfg = cfg = cfg or GoptConfig()
        d = cfg.d
        self.ems_emb = _mlp(6 + SLOT_FEATURES * N_SLOTS * cfg.faces, d)
        self.item_emb = _mlp(ITEM_FEATURES, d)
        self.blocks = nn.ModuleList(_Block(d, cfg.heads) for _ in range(cfg.blocks))
        self.q = nn.Linear(d, (N_SLOTS // 2) * d)  # one query per EMS corner
        self.k = nn.Linear(d, d)
        self.value = nn.Sequential(nn.Linear(2 * d, d), nn.ReLU(), nn.Linear(d, 1))
        self.scale = d**-0.5

    def forward(self, ems, ems_mask, items, feasible):
        """(logits (B, 8 F n_ems) with infeasible = -1e9, value (B,)), F = ``cfg.faces``.

        ems (B, n, 6 + 40 F) float, ems_mask (B, n) bool, items (B, 2 F, 4),
        feasible (B, n, 8 F) bool. Logit of (EMS e, face f, corner c, rotation r) =
        <q_c(e), k(item token 2 f + r)> / sqrt(d).
        """
        pad = ~ems_mask
        # a row without any real EMS would make attention NaN; unmask slot 0 (it is
        # infeasible anyway, so it never wins)
        pad = pad.clone()
        pad[:, 0] = False
        e, i = self.ems_emb(ems), self.item_emb(items)
        for blk in self.blocks:
            e, i = blk(e, i, pad)
        q = self.q(e).unflatten(-1, (N_SLOTS // 2, -1))  # (B, n, corner, d)
        logits = torch.einsum("bncd,bjd->bncj", q, self.k(i)) * self.scale
        # item token j = face * 2 + rotation; candidate order per EMS: face, corner, rotation
        logits = logits.unflatten(-1, (-1, 2)).permute(0, 1, 3, 2, 4).flatten(2)
        logits = logits.masked_fill(~feasible, NEG).flatten(1)
        m = (~pad).unsqueeze(-1).float()
        pooled = torch.cat([(e * m).sum(1) / m.sum(1).clamp(min=1), i.mean(1)], dim=-1)
        return logits, self.value(pooled).squeeze(-1)

"""Transformer-Select actor-critic (paper, "Network Architecture").

Inputs (a batch of observations, see :func:`step_sim.rl.features.obs_to_tensors`):
EMS tokens (B, E, 6), item-face tokens (B, N, 7), their time costs (B, N, 1), padding
masks for EMS and buffer items, the action mask and the preference w (B, 2). With
``ModelConfig.face_features`` the item-face tokens also get the placement features
(B, N, 2) of the env's ``face_features`` observation (beyond the paper).

- MLP embeddings; item and time embeddings are concatenated (d/2 each), so the time cost
  stays an explicit channel instead of being mixed into geometry before attention.
- Transformer-Select blocks: EMS self-attention, item-face self-attention, then
  bidirectional cross-attention (EMS <- items, items <- EMS); every attention layer is
  followed by a residual + LayerNorm and an FFN + LayerNorm.
- Actor: EMS and item tokens are each conditioned on the preference embedding; logits =
  scaled dot product item x EMS averaged over real EMS + a learned per-token bias
  (a single scalar bias would cancel in the softmax). Masked actions get -inf.
- Critic: masked-mean pooled EMS and item tokens + preference embedding -> MLP -> 2 values
  (space, time).

There are no positional encodings over buffer slots, so permuting buffer items permutes
the logits the same way, and one set of weights serves any buffer size k.
"""

from __future__ import annotations

import contextlib
import math

import torch
import torch.nn.functional as F
from torch import nn

from step_sim.errors import ConfigError
from step_sim.rl.train_config import ModelConfig

ITEM_FACE_COLUMNS = 7
"""Width of an ``item_faces`` observation row (placed size, position, rotated flag; see
step_sim.packing.env): the item embedding reads these, then the face features."""
FACE_FEATURE_SCALE = 25.0
"""Divides the face features (hollow cells, side-contact cell faces: 0 to a few tens)."""


def widen_face_features(state: dict, n_features: int) -> dict:
    """A state dict of a network that reads fewer face features (none, or the first few),
    made loadable by one that reads ``n_features``: the new input columns of the item
    embedding (the last ones) start at zero, so the wider network computes exactly what the
    old one did until training moves them."""
    w = state["item_embed.0.weight"]
    extra = torch.zeros(w.shape[0], ITEM_FACE_COLUMNS + n_features - w.shape[1], dtype=w.dtype)
    return {**state, "item_embed.0.weight": torch.cat([w, extra], 1)}


def mlp(n_in: int, n_hidden: int, n_out: int) -> nn.Sequential:
    return nn.Sequential(nn.Linear(n_in, n_hidden), nn.ReLU(), nn.Linear(n_hidden, n_out))


def _safe_pad(mask: torch.Tensor) -> torch.Tensor:
    """Key-padding mask (True = ignore) that never hides every key of a row (NaN softmax)."""
    pad = ~mask
    empty = pad.all(dim=1, keepdim=True)
    # branch-free (so a traced graph keeps it): un-hide key 0 of fully padded rows
    return torch.cat([pad[:, :1] & ~empty, pad[:, 1:]], dim=1)


class _Attn(nn.Module):
    """Multi-head attention + residual + LayerNorm, then FFN + residual + LayerNorm.

    The weights live in an ``nn.MultiheadAttention`` (so checkpoints keep its names), but
    the forward pass is written out: one packed projection for self-attention, two for
    cross-attention, and a plain softmax over the few tokens here. On CPU at these sizes
    (d 64, 25-30 tokens) that is about 1.3x faster for a training step than the module's
    own path, whose fused attention kernel is built for long sequences (``step-sim bench
    policy``, ``legacy`` rows); the outputs agree to float rounding (tested)."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        d = cfg.d_model
        self.attn = nn.MultiheadAttention(d, cfg.n_heads, batch_first=True)
        self.norm1 = nn.LayerNorm(d)
        self.ffn = mlp(d, d * cfg.ffn_mult, d)
        self.norm2 = nn.LayerNorm(d)

    def attend(self, q: torch.Tensor, kv: torch.Tensor, kv_pad: torch.Tensor) -> torch.Tensor:
        """``attn(q, kv, kv)`` with ``key_padding_mask=kv_pad``, its output only."""
        a = self.attn
        (b, n, d), m, h = q.shape, kv.shape[1], a.num_heads
        w, bias = a.in_proj_weight, a.in_proj_bias
        if q is kv:
            qs, ks, vs = F.linear(q, w, bias).split(d, -1)
        else:
            qs = F.linear(q, w[:d], bias[:d])
            ks, vs = F.linear(kv, w[d:], bias[d:]).split(d, -1)
        qs = qs.reshape(b, n, h, d // h).transpose(1, 2)
        ks = ks.reshape(b, m, h, d // h).transpose(1, 2)
        vs = vs.reshape(b, m, h, d // h).transpose(1, 2)
        att = (qs @ ks.transpose(-1, -2)) * (d // h) ** -0.5
        att = att.masked_fill(kv_pad[:, None, None, :], float("-inf")).softmax(-1)
        return a.out_proj((att @ vs).transpose(1, 2).reshape(b, n, d))

    def forward(self, q: torch.Tensor, kv: torch.Tensor, kv_pad: torch.Tensor) -> torch.Tensor:
        x = self.norm1(q + self.attend(q, kv, kv_pad))
        return self.norm2(x + self.ffn(x))


def _module_attend(self, q, kv, kv_pad):
    return self.attn(q, kv, kv, key_padding_mask=kv_pad, need_weights=False)[0]


@contextlib.contextmanager
def module_attention():
    """Inside the block every :class:`_Attn` runs ``nn.MultiheadAttention``'s own forward
    instead of :meth:`_Attn.attend` (the benchmark's old figure, and the test that the two
    agree). Not for use while another thread runs a network."""
    written = _Attn.attend
    _Attn.attend = _module_attend
    try:
        yield
    finally:
        _Attn.attend = written


class TransformerSelectBlock(nn.Module):
    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.ems_self = _Attn(cfg)
        self.item_self = _Attn(cfg)
        self.ems_from_item = _Attn(cfg)
        self.item_from_ems = _Attn(cfg)

    def forward(self, ems, items, ems_pad, item_pad):
        ems = self.ems_self(ems, ems, ems_pad)
        items = self.item_self(items, items, item_pad)
        # both directions read the post-self-attention tokens (symmetric update)
        ems2 = self.ems_from_item(ems, items, item_pad)
        items2 = self.item_from_ems(items, ems, ems_pad)
        return ems2, items2


def _masked_mean(x: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    m = mask.unsqueeze(-1).to(x.dtype)
    return (x * m).sum(1) / m.sum(1).clamp_min(1.0)


class StepNet(nn.Module):
    """Preference-conditioned Transformer-Select actor-critic."""

    def __init__(self, cfg: ModelConfig):
        super().__init__()
        self.cfg = cfg
        d = cfg.d_model
        self.ems_embed = mlp(6, d, d)
        self.item_embed = mlp(ITEM_FACE_COLUMNS + cfg.face_features, d, d // 2)
        self.time_embed = mlp(1, d, d - d // 2)
        self.blocks = nn.ModuleList(TransformerSelectBlock(cfg) for _ in range(cfg.n_blocks))
        self.pref_embed = mlp(2, d, d)
        self.actor_ems = mlp(2 * d, d, d)
        self.actor_item = mlp(2 * d, d, d)
        self.actor_bias = nn.Linear(d, 1)
        self.critic = mlp(3 * d, 2 * d, 2)

    def encode(self, batch: dict[str, torch.Tensor]):
        ems_mask = batch["ems_mask"] > 0
        item_mask = batch["item_mask"] > 0
        ems = self.ems_embed(batch["ems"] / self.cfg.coord_scale)
        units = batch["item_faces"] / self.cfg.coord_scale
        if self.cfg.face_features:
            if "face_features" not in batch:
                raise ConfigError(
                    "this network reads 'face_features' (build the env with face_features=True "
                    "or add them with step_sim.rl.features.with_face_features)"
                )
            feats = batch["face_features"][..., : self.cfg.face_features]
            units = torch.cat([units, feats / FACE_FEATURE_SCALE], -1)
        items = torch.cat(
            [
                self.item_embed(units),
                self.time_embed(batch["time_costs"] / self.cfg.time_scale),
            ],
            dim=-1,
        )
        ems_pad, item_pad = _safe_pad(ems_mask), _safe_pad(item_mask)
        for block in self.blocks:
            ems, items = block(ems, items, ems_pad, item_pad)
        return ems, items, ems_mask, item_mask

    def forward(self, batch: dict[str, torch.Tensor]) -> tuple[torch.Tensor, torch.Tensor]:
        """Returns (masked logits (B, N), values (B, 2))."""
        ems, items, ems_mask, item_mask = self.encode(batch)
        pref = self.pref_embed(batch["preference"])
        e = self.actor_ems(torch.cat([ems, pref[:, None].expand_as(ems)], -1))
        it = self.actor_item(torch.cat([items, pref[:, None].expand_as(items)], -1))
        scores = it @ e.transpose(1, 2) / math.sqrt(self.cfg.d_model)  # (B, N, E)
        m = ems_mask[:, None, :].to(scores.dtype)
        logits = (scores * m).sum(-1) / m.sum(-1).clamp_min(1.0)
        logits = logits + self.actor_bias(it).squeeze(-1)
        logits = logits.masked_fill(batch["action_mask"] <= 0, float("-inf"))
        pooled = torch.cat([_masked_mean(ems, ems_mask), _masked_mean(items, item_mask), pref], -1)
        return logits, self.critic(pooled)


def masked_distribution(logits: torch.Tensor) -> torch.distributions.Categorical:
    """Categorical over feasible actions; a row with no feasible action gets uniform logits
    (only happens for terminal padding rows, whose samples are never used)."""
    dead = torch.isinf(logits).all(-1, keepdim=True)
    logits = torch.where(dead, torch.zeros_like(logits), logits)
    return torch.distributions.Categorical(logits=logits)


def acting_trace(net: StepNet, example: dict[str, torch.Tensor]):
    """TorchScript trace of ``net`` for a learner's rollouts: not frozen, so it reads the
    module's own parameters and follows every optimizer step and ``load_state_dict``.
    MOPPO collects 1.1-1.2x faster with it than with the eager module (``step-sim bench
    policy``'s training rows). Falls back to the eager module if tracing fails."""
    import warnings

    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return torch.jit.trace(net, (example,), strict=False, check_trace=False)
    except (RuntimeError, TypeError):  # pragma: no cover - depends on the torch build
        return net


def traced(net: StepNet, example: dict[str, torch.Tensor]):
    """TorchScript trace of ``net`` for inference (~2.5x faster at batch 1 on CPU: the
    eager model is bound by per-op Python overhead). Shapes stay dynamic: the graph has
    no data-dependent branches. Falls back to the eager module if tracing fails."""
    import warnings

    try:
        with torch.no_grad(), warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return torch.jit.freeze(torch.jit.trace(net.eval(), (example,), strict=False))
    except (RuntimeError, TypeError):  # pragma: no cover - depends on the torch build
        return net

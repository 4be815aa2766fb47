"""`StepPolicy`: a trained STEP checkpoint behind the shared policy protocol."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import torch

from step_sim.rl.checkpoint import load_network
from step_sim.rl.features import single_obs_to_tensors, with_face_features
from step_sim.rl.networks import masked_distribution, traced

DEFAULT_CHECKPOINT = Path(__file__).resolve().parents[2] / "assets" / "checkpoints" / "step_k5.pt"


class StepPolicy:
    """Preference-conditioned Transformer-Select policy.

    ``greedy=True`` (default) takes the arg-max feasible action; ``greedy=False`` samples
    from the policy with the generator given to :meth:`reset`. Works for any buffer size:
    the network reads item-face tokens, not fixed slots.
    """

    name = "step"

    def __init__(
        self,
        checkpoint: str | Path | None = None,
        device: str = "cpu",
        greedy: bool = True,
        **_: object,
    ):
        if device == "cpu":
            # batch-1 inference is op-overhead bound: a second thread gains nothing and,
            # on a loaded 2-core machine, oversubscription made it ~10x slower (measured)
            torch.set_num_threads(1)
        self.checkpoint = Path(checkpoint) if checkpoint else DEFAULT_CHECKPOINT
        self.net, data = load_network(self.checkpoint)
        self.device = torch.device(device)
        self.net.to(self.device)
        self.config = data["config"]
        self.faces = tuple(self.config["faces"])  # the env is built with the trained faces
        self.n_ems = int(self.config["n_ems"])
        # the placement module it was trained with (older checkpoints: the heuristic)
        self.trained_placement = str(self.config.get("placement", "heuristic"))
        self.greedy = greedy
        self._fast = None  # traced on the first call (needs an example observation)
        self.rng = np.random.default_rng(0)

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng

    @torch.no_grad()
    def logits(self, obs: dict, preference: np.ndarray, env=None) -> np.ndarray:
        # EMS rows are sorted (z, y, x): keep the lowest n_ems, as in training
        obs = {**obs, "ems": obs["ems"][: self.n_ems], "ems_mask": obs["ems_mask"][: self.n_ems]}
        if self.net.cfg.face_features and env is not None:
            obs = with_face_features(env, obs)
        batch = {k: v.to(self.device) for k, v in single_obs_to_tensors(obs, preference).items()}
        if self._fast is None:
            self._fast = traced(self.net, batch) if self.device.type == "cpu" else self.net
        logits, _ = self._fast(batch)
        return logits[0].cpu().numpy()

    def act(self, env, obs: dict, preference: np.ndarray) -> int:
        logits = self.logits(obs, preference, env)
        if self.greedy:
            return int(np.argmax(logits))
        probs = masked_distribution(torch.as_tensor(logits)[None]).probs[0].numpy()
        return int(self.rng.choice(len(probs), p=probs / probs.sum()))

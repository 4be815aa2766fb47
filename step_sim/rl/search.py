"""STEP + lookahead: the trained network proposes, a short search over known items decides.

Beyond the paper (reported as its own row, never as STEP). At each decision the network's
``top`` most likely feasible item-faces are expanded by the teacher's lookahead
(:func:`step_sim.rl.teacher.teacher_scores` with ``see_next=False``: only items already in
the buffer, so no privileged information), ``horizon`` placements deep. The action is the
argmax of

    lookahead score + prior_weight * log pi(a | s, w)

so the network both prunes the search (``top``) and breaks near-ties (``prior_weight``).
``top`` large and ``prior_weight`` 0 is the plain ``lookahead`` baseline.

``top`` 6 was picked among 3 / 6 / 10 on 20 tuning episodes (seeds of SeedSequence(999),
k = 5, w_space 0.97, before the contact term existed): 89.84 / 51.65, 90.45 / 51.00,
90.10 / 51.55 (the same as the plain search). Prior weights 0.001 and 0.005 moved it to
89.37 / 49.30 and 87.73 / 48.25 (towards the network's own choices), so the default is 0.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.errors import ConfigError
from step_sim.rl.policy import StepPolicy
from step_sim.rl.teacher import CONTACT_WEIGHT, default_waste_weight, teacher_scores


class StepSearchPolicy:
    """Network-pruned lookahead over known buffer items (see module docstring)."""

    name = "step-search"

    def __init__(
        self,
        checkpoint: str | Path | None = None,
        top: int = 6,
        horizon: int = 1,
        prior_weight: float = 0.0,
        waste_weight: float | None = None,
        contact_weight: float = CONTACT_WEIGHT,
        **_: object,
    ) -> None:
        if int(top) < 1 or int(horizon) < 0 or prior_weight < 0:
            raise ConfigError(
                f"step-search needs top >= 1, horizon >= 0, prior_weight >= 0; got top={top}, "
                f"horizon={horizon}, prior_weight={prior_weight}"
            )
        self.net = StepPolicy(checkpoint)
        self.top, self.horizon, self.prior_weight = int(top), int(horizon), float(prior_weight)
        self.waste_weight = waste_weight
        self.contact_weight = float(contact_weight)
        # the env is built like the network's (registry / CLI read these)
        self.faces, self.n_ems = self.net.faces, self.net.n_ems
        self.trained_placement = self.net.trained_placement
        self.checkpoint = self.net.checkpoint

    def reset(self, rng: np.random.Generator) -> None:
        self.net.reset(rng)

    def act(self, env, obs: dict, preference: np.ndarray) -> int:
        logits = self.net.logits(obs, preference, env).astype(np.float64)
        valid = np.flatnonzero(obs["action_mask"] > 0)
        roots = valid[np.argsort(-logits[valid], kind="stable")[: self.top]]
        ww = self.waste_weight
        if ww is None:
            ww = default_waste_weight(env.unwrapped.placement.name)
        scores = teacher_scores(
            env.unwrapped, obs, preference, self.horizon, ww, see_next=False, actions=roots,
            contact_weight=self.contact_weight,
        )  # fmt: skip
        if self.prior_weight > 0:
            lv = logits[valid]
            logp = logits - (lv.max() + np.log(np.exp(lv - lv.max()).sum()))
            scores = scores + self.prior_weight * np.where(np.isfinite(scores), logp, 0.0)
        return int(np.argmax(scores))

"""Learning the linear placement's weights with the noisy cross-entropy method (CEM).

Each generation draws ``population`` weight vectors from a diagonal Gaussian, plays each on
the same ``episodes`` fresh seeded item streams (buffer 1, the ``objective`` rule: top face
only or the three principal faces; the env's termination: the first item that fits nowhere
ends the episode), and refits the Gaussian to the
``elites`` with the highest mean utilization, adding ``noise`` to the spread so it does not
collapse early (Szita & Lorincz 2006, Neural Computation 18(12)). Every ``validate_every``
generations the mean is scored on a fixed validation set; the best validated mean is the
result. Training and validation streams come from their own seed sequences, so they share
no episode with ``step-sim evaluate``'s seeds.

The run folder holds ``state.json`` (the Gaussian, the generator state, the history; written
atomically after every generation, so a killed run resumes where it stopped and replays the
same draws), ``log.csv`` and ``placement_cem.json`` (the best validated weights).
"""

from __future__ import annotations

import csv
import io
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from step_sim.errors import CheckpointError, ConfigError, unknown_name
from step_sim.files import read_json, write_json, write_text
from step_sim.jit import njit, prange
from step_sim.packing._linear_kernel import (
    FEATURES,
    N_FEATURES,
    OBJECTIVE_FACES,
    TIMED_OBJECTIVES,
    packed_volume,
)
from step_sim.packing.costs import AssignedCost
from step_sim.packing.items import episode_sampler
from step_sim.packing.placement_linear import PlacementWeights, load_weights

STATE_SCHEMA = "step-sim.placement-cem-state/1"
LOG_FIELDS = ("generation", "cpu_minutes", "best_util", "mean_util", "validation_util")
_TRAIN_TAG, _VALIDATION_TAG = 0xCE01, 0xCE02  # seed-sequence keys of the two stream sets


@dataclass
class CemConfig:
    """One CEM run of the linear placement (defaults: the shipped weights' run)."""

    seed: int = 0
    """Root seed (training and validation streams, weight draws)."""
    objective: str = "top-face-space"
    """The buffer-1 rule whose utilization is maximised: ``top-face-space`` (top face only,
    the shipped ``cem`` weights), ``reorient-space`` (best of the principal faces) or
    ``reorient-time`` (the least assigned time cost of the five faces, space breaking ties:
    the faces a policy at the time end of the front picks)."""
    generations: int = 60
    """Generations to run."""
    population: int = 48
    """Weight vectors drawn per generation."""
    elites: int = 10
    """Best vectors the Gaussian is refitted to."""
    episodes: int = 128
    """Fresh item streams per generation (every vector plays the same ones)."""
    validation_episodes: int = 300
    """Fixed streams the mean is validated on."""
    validate_every: int = 10
    """Generations between validations (and always after the last)."""
    start: str | None = None
    """Weights file (``step-sim.placement-weights/1``) the Gaussian starts at; None: the
    contact module's order (:data:`START`). A refinement run starts at a finished run's
    result with a smaller ``init_std``."""
    init_std: float = 0.5
    """Initial spread of every weight."""
    noise: float = 0.02
    """Added to the elites' spread each generation."""
    stream_items: int = 400
    """Items per stream (an episode that used them all is an error, not a result)."""
    bin_size: tuple[int, int, int] = (10, 10, 10)
    """Bin (cells)."""
    item_low: int = 1
    """Smallest item dim."""
    item_high: int = 5
    """Largest item dim."""

    def check(self) -> None:
        ints = ("generations", "population", "elites", "episodes", "validation_episodes",
                "validate_every", "stream_items")  # fmt: skip
        for name in ints:
            if getattr(self, name) < 1:
                raise ConfigError(f"cem {name}={getattr(self, name)} must be >= 1")
        if self.objective not in OBJECTIVE_FACES:
            raise unknown_name("cem objective", self.objective, OBJECTIVE_FACES)
        if self.elites > self.population:
            raise ConfigError(f"cem elites={self.elites} must be <= population={self.population}")
        if not (self.init_std > 0 and self.noise >= 0):
            raise ConfigError(
                f"cem init_std={self.init_std} must be > 0 and noise={self.noise} >= 0"
            )
        if len(self.bin_size) != 3 or min(self.bin_size) < 1:
            raise ConfigError(f"cem bin_size={self.bin_size} must be three positive cells")
        if self.start is not None:
            load_weights(self.start)  # a missing or malformed file fails here, before work


# the contact module's order as a starting point: hollow cells, then side contact, then z
START = np.zeros(N_FEATURES)
START[:6] = (1.0, -0.01, 0.005, 0.0, 1e-4, 1e-5)  # the rest: 0


# the faces that place each principal size (top; front or back; left or right)
_SIZE_FACES = (("top",), ("front", "back"), ("left", "right"))


def streams(cfg: CemConfig, env_seeds) -> tuple[np.ndarray, np.ndarray]:
    """The streams ``PackingEnv.reset(seed=s)`` draws: (n, stream_items, 3) item dims and
    (n, stream_items, 3) time costs, per principal placed size the least assigned cost of the
    faces that place it (all 0 unless the objective is timed)."""
    dims = np.zeros((len(env_seeds), cfg.stream_items, 3), dtype=np.int64)
    costs = np.zeros((len(env_seeds), cfg.stream_items, 3), dtype=np.float64)
    timed, model = cfg.objective in TIMED_OBJECTIVES, AssignedCost()
    for i, s in enumerate(env_seeds):
        sampler = episode_sampler(s, cfg.item_low, cfg.item_high, bin_size=cfg.bin_size)
        for t in range(cfg.stream_items):
            item = sampler.next()
            dims[i, t] = item.dims
            if timed:
                costs[i, t] = [min(model.time_cost(item, f) for f in fs) for fs in _SIZE_FACES]
    return dims, costs


def stream_seeds(cfg: CemConfig, tag: int, n: int, start: int = 0) -> list[int]:
    """Env seeds ``start .. start + n - 1`` of one of the run's two stream sets."""
    gen = np.random.default_rng(np.random.SeedSequence((cfg.seed, tag)))
    return [int(s) for s in gen.integers(0, 2**31 - 1, size=start + n)[start:]]


def validation_seeds(cfg: CemConfig, n: int, start: int = 0) -> list[int]:
    """Env seeds of the validation sequence: the first ``validation_episodes`` validate a run,
    later ones are held out for comparing finished runs (``experiments/cem_holdout.py``)."""
    return stream_seeds(cfg, _VALIDATION_TAG, n, start)


@njit(parallel=True, cache=True)
def _volumes(items, costs, height, weights, shape, n_faces):
    n, m = weights.shape[0], items.shape[0]
    out = np.zeros((n, m), dtype=np.int64)
    for q in prange(n * m):
        w, e = weights[q // m], q % m
        out[q // m, e] = packed_volume(items[e], costs[e], height, w, shape, n_faces)
    return out


def utilizations(
    cfg: CemConfig, items: tuple[np.ndarray, np.ndarray], weights: np.ndarray
) -> np.ndarray:
    """(vectors, episodes) utilization of each weight vector on each stream (``items``: what
    :func:`streams` returns)."""
    L, W, H = cfg.bin_size
    dims, costs = items
    vol = _volumes(dims, costs, H, np.atleast_2d(weights).astype(np.float64), np.array([L, W]),
                   OBJECTIVE_FACES[cfg.objective])  # fmt: skip
    if (vol < 0).any():
        raise ConfigError(f"cem stream_items={cfg.stream_items} is too short: an episode placed "
                          "every item of its stream; raise stream_items")  # fmt: skip
    return vol / float(L * W * H)


def _log_text(history: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, LOG_FIELDS)
    w.writeheader()
    w.writerows({k: row.get(k, "") for k in LOG_FIELDS} for row in history)
    return buf.getvalue()


def _load_state(path: Path, config: dict) -> dict:
    """The saved state, refused unless it was made with ``config`` (the run's, as JSON)."""
    state = read_json(path, "cem state", CheckpointError)
    if not isinstance(state, dict) or state.get("schema") != STATE_SCHEMA:
        raise CheckpointError(f"cem state {str(path)!r}: schema must be {STATE_SCHEMA!r}")
    if state.get("config") != config:
        raise CheckpointError(f"cem state {str(path)!r} was made with another config; "
                              "resume with the same --set values or start a new folder")  # fmt: skip
    if state.get("features") != list(FEATURES):
        raise CheckpointError(f"cem state {str(path)!r}: features differ from {FEATURES}")
    return state


def tune(cfg: CemConfig, out: Path, resume: bool = False, stop_after: int | None = None) -> Path:
    """Run (or resume) the CEM in ``out``; returns the best validated weights' path."""
    cfg.check()
    out = Path(out)
    state_path = out / "state.json"
    config = asdict(cfg) | {"bin_size": list(cfg.bin_size)}
    if resume and state_path.exists():
        state = _load_state(state_path, config)
    else:
        rng = np.random.default_rng(np.random.SeedSequence((cfg.seed, 0xCE03)))
        mean = START if cfg.start is None else load_weights(cfg.start).array()
        state = {"schema": STATE_SCHEMA, "config": config, "features": list(FEATURES),
                 "generation": 0, "mean": mean.tolist(), "std": [cfg.init_std] * N_FEATURES,
                 "rng": rng.bit_generator.state, "cpu_minutes": 0.0, "history": [],
                 "best": None}  # fmt: skip
    rng = np.random.default_rng()
    rng.bit_generator.state = state["rng"]
    validation = streams(cfg, validation_seeds(cfg, cfg.validation_episodes))
    done = 0
    while state["generation"] < cfg.generations and (stop_after is None or done < stop_after):
        g = state["generation"]
        t0 = time.process_time()
        mean, std = np.array(state["mean"]), np.array(state["std"])
        items = streams(cfg, stream_seeds(cfg, _TRAIN_TAG, cfg.episodes, g * cfg.episodes))
        pop = mean + std * rng.standard_normal((cfg.population, N_FEATURES))
        pop[0] = mean  # the current mean plays too: its row is the log's mean_util
        util = utilizations(cfg, items, pop).mean(axis=1)
        elite = pop[np.argsort(-util, kind="stable")[: cfg.elites]]
        row = {"generation": g + 1, "best_util": round(float(util.max()) * 100, 3),
               "mean_util": round(float(util[0]) * 100, 3)}  # fmt: skip
        state["mean"] = elite.mean(axis=0).tolist()
        state["std"] = (elite.std(axis=0) + cfg.noise).tolist()
        if (g + 1) % cfg.validate_every == 0 or g + 1 == cfg.generations:
            v = float(utilizations(cfg, validation, np.array(state["mean"])).mean())
            row["validation_util"] = round(v * 100, 3)
            if state["best"] is None or v > state["best"]["validation_util"]:
                state["best"] = {"validation_util": v, "generation": g + 1,
                                 "weights": list(state["mean"])}  # fmt: skip
        state["cpu_minutes"] += (time.process_time() - t0) / 60
        row["cpu_minutes"] = round(state["cpu_minutes"], 2)
        state["history"].append(row)
        state["generation"] = g + 1
        state["rng"] = rng.bit_generator.state
        write_json(state_path, state)
        write_text(out / "log.csv", _log_text(state["history"]))
        done += 1
    return write_best(cfg, out, state)


def write_best(cfg: CemConfig, out: Path, state: dict) -> Path:
    """``out/placement_cem.json`` from the best validated mean so far (the start if none)."""
    best = state["best"]
    weights = best["weights"] if best else state["mean"]
    provenance = {"tuner": "step_sim.packing.placement_cem", "config": state["config"],
                  "generations_run": state["generation"], "cpu_minutes": round(state["cpu_minutes"], 2),
                  "validation_util": None if best is None else round(best["validation_util"] * 100, 3),
                  "chosen_generation": None if best is None else best["generation"]}  # fmt: skip
    return PlacementWeights(tuple(weights), provenance).save(out / "placement_cem.json")


CONFIGS = {"placement-cem": CemConfig}
"""Named CEM configs (``step-sim train --config placement-cem``)."""

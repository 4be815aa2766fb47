"""The seeded trial plan of ``step-sim calibrate``: which box, face, surface and level.

Main trials: for each mass class (``step_sim.cartons``: light / medium / heavy, the
tertiles of the item stream's box mass) ``trials`` boxes are drawn from the packing item
stream restricted to that class (dims uniform 1..5 cells, kept when the box's mass is in
the class). Every box is picked by every face, each face with its own random free-floor
target of the 10 x 10 grid, in every surface category at every start level (paired:
faces, categories and levels are compared on equal boxes; a face x class cell still has
``trials`` distinct boxes). The targets lie on the paper's 10 x 10 grid (the shipped
tables) or on another named bin's floor (``--bin whole``: the physical tasks' grid, whose
targets lie farther from the belt; each trial then carries a ``bin`` key and its cell is
laid out for that bin, ``sim.layout.layout_for``). Sharing the boxes across faces compiles a fifth of the cells
(a cell is compiled per box and category, ~0.6 s each). The default start level is 0 only:
``ExecutorConfig.load_speed`` chooses each carry's level from the load, so the start level
is a lower bound and level 0 lets the load rule decide (``--levels 0,2,4`` restores the
sweep). 5 faces x 3 classes x 3 categories x 20 = 900 trials at ``--trials 20``.

Low trials: per side face, ``low_trials`` boxes one cell high (h = 1, so that face is one
cell high on the conveyor; l and w uniform 1..5) in every category at the plan's fastest
start level, from their own seeded stream (``"size_class": "low"``); they feed the table's
``low_box_faces`` block. ``quick_plan`` is the smoke run of ``--quick``.
"""

from __future__ import annotations

import itertools

import numpy as np

from step_sim.bins import BINS, PAPER_BIN, GridBin, grid_bin
from step_sim.cartons import FACES, MASS_CLASSES, carton_mass, draw_dims_in_class, mass_class
from step_sim.errors import ConfigError

CATEGORIES = (0, 1, 2)
DEFAULT_LEVELS = (0,)
"""Start levels of the main trials: 0, the load rule's choice (see the module docstring)."""
LOW_FACES = ("front", "back", "left", "right")
DEFAULT_LOW_TRIALS = 4
"""Low boxes per side face (x 3 categories: 48 trials). Fewer than the main trials: the
block prices one geometric case (a one-cell-high side face; the calibration of commit
112c379 placed 0 of 48 such trials), and they are the slowest trials (one worker on the
shared 2-core machine at load ~4: 26.6 s of wall per low trial, 11.6 s per main trial,
3 and 15 trials sampled)."""
QUICK_DIMS = (2, 3)
"""``--quick``: boxes of 2..3 cells per edge (small, light, fast to carry)."""


def check_plan(trials: int, levels, low_trials: int = 0) -> tuple[int, ...]:
    """Range-check the plan's inputs (one-line ``ConfigError``s); returns the levels."""
    from step_sim.control.speed import speed_level

    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ConfigError(f"--trials must be an integer >= 1, got {trials!r}")
    if isinstance(low_trials, bool) or not isinstance(low_trials, int) or low_trials < 0:
        raise ConfigError(f"--low-trials must be an integer >= 0, got {low_trials!r}")
    levels = tuple(levels)
    if not levels:
        raise ConfigError("--levels needs at least one start level, e.g. 0 or 0,2,4")
    if len(set(levels)) != len(levels):
        raise ConfigError(f"--levels {levels} repeats a level")
    for lv in levels:
        speed_level(lv)  # range check with the standard message
    return levels


def parse_levels(text: str) -> tuple[int, ...]:
    """``"0,2,4"`` -> (0, 2, 4), range-checked."""
    try:
        levels = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise ConfigError(f"--levels {text!r} must be integers like 0 or 0,2,4") from None
    return check_plan(1, levels)


def planned_trial(face: str, category: int, level: int, dims, position, **extra) -> dict:
    """One planned trial (the keys, in this order, are what the plan's hash covers)."""
    mass = carton_mass(dims)
    return {"face": face, "category": int(category), "level": int(level), "dims": tuple(dims),
            "position": position, "mass_kg": round(mass, 4), "mass_class": mass_class(mass),
            **extra}  # fmt: skip


def floor_position(
    rng: np.random.Generator, face: str, dims, packing_bin: GridBin = BINS[PAPER_BIN]
) -> list[int]:
    """A random grid position on ``packing_bin``'s floor where the box, placed by
    ``face``, fits and misses the kept-out blocks (drawn again until it does)."""
    from step_sim.control.grasp import place_rotation
    from step_sim.packing.placement_tool import on_spots

    size = (np.abs(place_rotation(face)) @ np.array(dims, float)).astype(int)
    grid = packing_bin.size
    floor_blocks = [(lo[0], lo[1], hi[0], hi[1]) for lo, hi in packing_bin.keep_out if lo[2] == 0]
    while True:
        pos = [int(rng.integers(0, grid[a] - int(size[a]) + 1)) for a in range(2)]
        if not on_spots(floor_blocks, pos, size):
            return pos + [0]


def with_bin(plan: list[dict], bin_name: str) -> list[dict]:
    """Each planned trial with its packing bin (a ``bin`` key, so in the plan's hash and
    the trials file), unless it is the paper's grid (the trials of the shipped tables)."""
    if bin_name == PAPER_BIN:
        return plan
    return [{**t, "bin": bin_name} for t in plan]


def trial_bin(trial: dict) -> str:
    """The packing bin a planned trial's cell is laid out for (its ``bin`` key; the
    paper's grid without)."""
    return str(trial.get("bin", PAPER_BIN))


def plan_trials(
    trials: int,
    seed: int,
    levels=DEFAULT_LEVELS,
    low_trials: int = DEFAULT_LOW_TRIALS,
    bin_name: str = PAPER_BIN,
) -> list[dict]:
    """The seeded trial list: one dict per trial (face, category, level, dims, position,
    mass), the main trials first, then the low-box trials; targets on the floor of the
    bin ``bin_name`` (``step_sim.bins``; the draw is the paper grid's where its targets
    fit)."""
    levels = check_plan(trials, levels, low_trials)
    packing_bin = grid_bin(bin_name)
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0])
    out = []
    for cls in MASS_CLASSES:
        for _ in range(trials):
            dims = draw_dims_in_class(rng, cls)
            for face in FACES:
                pos = floor_position(rng, face, dims, packing_bin)
                for cat, level in itertools.product(CATEGORIES, levels):
                    out.append(planned_trial(face, cat, level, dims, pos))
    low = plan_low_trials(low_trials, seed, min(levels), packing_bin)
    return with_bin(out + low, bin_name)


def plan_low_trials(
    trials: int, seed: int, level: int = 0, packing_bin: GridBin = BINS[PAPER_BIN]
) -> list[dict]:
    """Per side face ``trials`` boxes one cell high (h = 1), every category."""
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(2)[1])
    out = []
    for face in LOW_FACES:
        for _ in range(trials):
            dims = (*(int(d) for d in rng.integers(1, 6, size=2)), 1)
            pos = floor_position(rng, face, dims, packing_bin)
            for cat in CATEGORIES:
                out.append(planned_trial(face, cat, level, dims, pos, size_class="low"))
    return out


def quick_plan(seed: int, bin_name: str = PAPER_BIN) -> list[dict]:
    """``--quick``: one small light box picked by its top face in each surface category
    at start level 0 (3 trials; a smoke run of the whole pipeline, not a calibration)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(3)[2])
    dims = draw_dims_in_class(rng, "light", *QUICK_DIMS)
    pos = floor_position(rng, "top", dims, grid_bin(bin_name))
    return with_bin([planned_trial("top", cat, 0, dims, pos) for cat in CATEGORIES], bin_name)

"""A resumable store of closed-loop physics episodes, shared by the physics experiments.

Physics episodes take minutes each on this machine, so a table of 20 seeds x several
policies spans sessions. Each episode's record is written (atomically, validated) to
``<store>/<row>/e<index>.json`` as soon as it finishes; a later run plays only the
episodes that are missing, so an interrupted run loses at most the episodes in flight.
Rows are named specs (policy, checkpoint, preference) on ``pack_buffer3`` with the
measured table; episode i of every row has the same item stream, policy seed and physics
seed (``EpisodeSpec(seed=S, index=i)``), so rows are paired.

The store keeps ``meta.json`` per row (the spec and the commit each episode was played
at): a table built from it says which code produced it. A row played on a cell whose seal
is scaled (``EpisodeSpec.seal_scale``, the seal sensitivity study) lives in its own folder,
``<row>-s<scale>`` (:func:`row_folder`).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

from step_sim.bins import BINS
from step_sim.episodes import EpisodeSpec
from step_sim.files import read_json, write_json

TABLE = "assets/costs/measured.json"
META_SCHEMA = "step-sim.store-meta/1"
"""Schema of a row's ``meta.json`` (``step-sim validate`` skips it in a folder)."""
W_STEP = (0.95, 0.05)
"""Preference of the STEP rows (the paper's w)."""
ROWS = {
    "step": ("step", "assets/checkpoints/step_k5.pt", W_STEP),
    "step-measured": ("step", "assets/checkpoints/step_measured_k5.pt", W_STEP),
    # the highest w_space whose grid twin (tuning seed 1, 10 episodes) saved >= 25 % of
    # ReorientSpace-3's time at <= 3 points of utilization lost: 27.0 % at +1.7 points
    "step-measured-w85": ("step", "assets/checkpoints/step_measured_k5.pt", (0.85, 0.15)),
    # the highest w_space whose grid twin (tuning seed 1, 20 episodes, planning with the
    # slot table) saved >= 25 % of ReorientSpace-3's time at the 95 % interval's low end:
    # 29.4 % [26.3, 32.9] at -0.9 points lost (w 0.9: 27.3 % [23.5, 31.3];
    # experiments/preference_tuning.py, results/preference_tuning.json)
    "step-measured-slot": ("step", "assets/checkpoints/step_measured_slot_k3.pt", (0.85, 0.15)),
    # lower w_space values, played on the tuning seed 1 (store physics_runs_tune_s1) to see
    # how the physics saving moves with w before another evaluation row
    "step-measured-slot-w75": ("step", "assets/checkpoints/step_measured_slot_k3.pt", (0.75, 0.25)),
    "step-measured-slot-w65": ("step", "assets/checkpoints/step_measured_slot_k3.pt", (0.65, 0.35)),
    # the measured-slot row's w on the other two checkpoints, for the fresh-seed check:
    # at one preference the rows differ only in training (assigned units, face x surface
    # table, face x surface + slot table)
    "step-assigned-w75": ("step", "assets/checkpoints/step_k5.pt", (0.75, 0.25)),
    "step-measured-w75": ("step", "assets/checkpoints/step_measured_k5.pt", (0.75, 0.25)),
    # STEP trained on the slot table plus the target-height term, at the same w as
    # step-measured-slot-w75 (declared before any of its episodes)
    "step-measured-height-w75": (
        "step",
        "assets/checkpoints/step_measured_height_k3.pt",
        (0.75, 0.25),
    ),
    # step-measured-slot continued on the whole bin's grid (config step-measured-slot-whole),
    # at the measured-slot row's w (declared before any of its episodes)
    "step-measured-slot-whole": (
        "step",
        "assets/checkpoints/step_measured_slot_whole_k3.pt",
        (0.85, 0.15),
    ),
    # step-measured-slot-whole continued on the table measured in the whole bin (config
    # step-measured-whole-table), at the measured-slot row's w (declared before any of its
    # episodes; the grid twin's tuning, seed 1, found the trade flat: 20.7 / 21.3 / 22.0 %
    # saved at w 0.85 / 0.7 / 0.55, +2.5 / +0.9 / -0.2 points of utilization)
    "step-measured-whole-table": (
        "step",
        "assets/checkpoints/step_measured_whole_table_k3.pt",
        (0.85, 0.15),
    ),
    "reorient-space": ("reorient-space", None, (0.5, 0.5)),
    "top-face-space": ("top-face-space", None, (0.5, 0.5)),
    # the heuristics on the STEP network's placement module (ROW_PLACEMENTS): the paper's
    # rows "share GOPT as their placement module, and differ only in their item's face
    # selection strategy" (declared before any of their episodes)
    "reorient-space-contact": ("reorient-space", None, (0.5, 0.5)),
    "top-face-space-contact": ("top-face-space", None, (0.5, 0.5)),
}
"""Row name -> (policy, checkpoint, preference)."""
ROW_TABLES = {
    "step-measured-slot": "assets/costs/measured_slot.json",
    "step-measured-slot-whole": "assets/costs/measured_slot.json",
    "step-measured-slot-w75": "assets/costs/measured_slot.json",
    "step-measured-slot-w65": "assets/costs/measured_slot.json",
    "step-measured-whole-table": "assets/costs/measured_slot_whole.json",
    "step-measured-height-w75": "assets/costs/measured_height.json",
}
"""Rows that plan with another table than :data:`TABLE` (the one their policy trained on)."""
ROW_PLACEMENTS = {
    "reorient-space-contact": "contact-tool",
    "top-face-space-contact": "contact-tool",
}
"""Rows whose placement module is named (``EpisodeSpec.placement``); the others pack with
their policy's own (STEP: the module it trained with, contact; the heuristics: heuristic),
tool-aware in physics."""


def parser(doc: str, rows) -> argparse.ArgumentParser:
    """The options the store's table scripts share (episodes, seed, rows, store, out)."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--play", type=int, default=1, help="1: play missing episodes first")
    ap.add_argument("--rows", default=",".join(rows), help=f"subset of {','.join(rows)}")
    ap.add_argument("--store", type=Path, default=Path("experiments/results/physics_runs_r21"))
    ap.add_argument("--bin", default="paper", choices=sorted(BINS),
                    help="the store's packing bin (paper: rounds 21-24; whole: the whole bin)")  # fmt: skip
    ap.add_argument("--creep", action="store_true",
                    help="the store's episodes carry boxes at a creep (EpisodeSpec.cell_creep)")  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    return ap


def row_spec(
    name: str, seed: int, max_items: int | None = None, bin: str = "paper", creep: bool = False
) -> EpisodeSpec:
    """The row's physics spec on ``bin`` (the stores of rounds 21-24 are of the paper's);
    ``creep``: ``EpisodeSpec.cell_creep`` (whole-bin round 5)."""
    if name not in ROWS:
        raise SystemExit(f"unknown row {name!r}; allowed: {', '.join(ROWS)}")
    policy, ckpt, pref = ROWS[name]
    return EpisodeSpec(policy=policy, checkpoint=ckpt, preference=pref, task="pack_buffer3",
                       seed=seed, cost_model=ROW_TABLES.get(name, TABLE),
                       max_items=max_items, bin=bin, cell_creep=creep,
                       placement=ROW_PLACEMENTS.get(name))  # fmt: skip


def row_folder(row: str, seal_scale: float = 1.0) -> str:
    """The store folder of a row's episodes: the row's name, or ``<row>-s<scale>`` for the
    row played on a cell whose seal is scaled (``EpisodeSpec.seal_scale``)."""
    return row if float(seal_scale) == 1.0 else f"{row}-s{float(seal_scale):g}"


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=True)  # fmt: skip
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


CODE_COMMIT = _commit()
"""The commit this process's code was loaded from (HEAD can move while it runs)."""


def table_hash(row: str | None = None) -> str:
    """First 12 hex digits of the SHA-256 of ``row``'s planning table as it is now."""
    import hashlib

    return hashlib.sha256(Path(ROW_TABLES.get(row, TABLE)).read_bytes()).hexdigest()[:12]


def episode_path(store: Path, row: str, index: int) -> Path:
    return store / row / f"e{index:03d}.json"


def missing(store: Path, row: str, episodes: int) -> list[int]:
    return [i for i in range(episodes) if not episode_path(store, row, i).exists()]


def play_missing(store: Path, row: str, episodes: int, seed: int, workers: int = 1,
                 max_items: int | None = None, seal_scale: float = 1.0,
                 bin: str = "paper", creep: bool = False) -> int:  # fmt: skip
    """Play the row's episodes 0..episodes-1 that the store lacks; returns how many.
    ``seal_scale``: the row on a cell with that seal (``EpisodeSpec.seal_scale``), in its
    own folder (:func:`row_folder`). ``bin``: the packing bin, which must be the store's
    (its ``meta.json`` names it; a store without the name is of the paper's bin).
    ``creep``: ``EpisodeSpec.cell_creep``, which must be the store's (``meta.json``'s
    ``creep``; a store without it was played without the creep)."""
    from step_sim.bridge.play import play_all

    folder = row_folder(row, seal_scale)
    todo = missing(store, folder, episodes)
    if not todo:
        return 0
    base = row_spec(row, seed, max_items, bin, creep)
    if float(seal_scale) != 1.0:
        base = replace(base, seal_scale=float(seal_scale))
    specs = [replace(base, index=i) for i in todo]
    meta_path = store / folder / "meta.json"
    meta = (
        read_json(meta_path, "store meta")
        if meta_path.exists()
        else {
            "schema": META_SCHEMA,
            "spec": repr(base),
            "bin": bin,
            "creep": bool(creep),
            "episodes": {},
        }  # fmt: skip
    )
    if meta.get("bin", "paper") != bin:
        raise SystemExit(
            f"store {store / folder} is of bin {meta.get('bin', 'paper')!r}, not {bin!r}"
        )
    if bool(meta.get("creep", False)) != bool(creep):
        raise SystemExit(
            f"store {store / folder} was played with creep={meta.get('creep', False)}, not {creep}"
        )
    commit = CODE_COMMIT
    table = table_hash(row)

    def save(k: int, rec: dict) -> None:
        i = todo[k]
        write_json(episode_path(store, folder, i), rec)
        meta["episodes"][str(i)] = {"commit": commit, "table": table,
                                    "wall_s": rec["sim"]["wall_s"]}  # fmt: skip
        write_json(meta_path, meta)
        m = rec["sim"]
        print(f"{folder} e{i}: {len(m['actions'])} actions, {m['outcomes']['placed']} on target, "
              f"util {100 * rec['utilization']:.1f} %, wall {m['wall_s']:.0f} s",
              file=sys.stderr, flush=True)  # fmt: skip

    play_all(specs, min(workers, len(specs)), save)
    return len(todo)


def load(store: Path, row: str, episodes: int) -> list[dict]:
    """The stored records of episodes 0..episodes-1 that exist, in index order."""
    return [
        read_json(episode_path(store, row, i), "stored episode")
        for i in range(episodes)
        if episode_path(store, row, i).exists()
    ]


def commits(store: Path, row: str) -> list[str]:
    """The distinct "commit / table" pairs the row's stored episodes were played with."""
    meta_path = store / row / "meta.json"
    if not meta_path.exists():
        return []
    eps = read_json(meta_path, "store meta")["episodes"].values()
    return sorted({f"{e['commit']} / {e.get('table', '?')}" for e in eps})

"""`step-sim demo --out DIR`: one short headless physics episode with the shipped policy.

Uses the learned ``step`` policy with ``assets/checkpoints/step_k5.pt`` when that file
exists and loads, else the ``reorient-time`` baseline (and says so). The grid decisions
use the physics-calibrated cost table ``assets/costs/measured.json`` when shipped, at the
paper's preference (w_space 0.95). The arm executes the first ``--items`` placements in
the MuJoCo cell; an mp4 (the overview and a top-down view into the bin) and the record +
metrics JSON are written to DIR. The video is captioned per action
(``step_sim.bridge.video``).

The default seed shows what the cell is for, a reorientation: with the shipped STEP at
that preference in the whole bin (the physical default), seed 37 is the first of seeds
0-39 whose grid episode picks a box by a side face first (seeds 2, 28 and 36 do within
four actions; the others start with four top picks; searched once). In the paper's bin
seed 13 did so within three actions.
"""

from __future__ import annotations

import argparse
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CHECKPOINT = ROOT / "assets" / "checkpoints" / "step_k5.pt"
TABLE = ROOT / "assets" / "costs" / "measured.json"
DEMO_SEED = 37
"""Root seed of the demo episode (see the module docstring)."""
DEMO_PREFERENCE = (0.95, 0.05)
"""[w_space, w_time]: the paper's preference."""


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("demo", help="short headless physics episode with the shipped policy")
    p.add_argument("--out", type=Path, default=Path("out/demo"))
    p.add_argument("--seed", type=int, default=DEMO_SEED)
    p.add_argument("--items", type=int, default=4, help="placements executed in physics")
    p.add_argument("--task", default="pack_buffer3")
    p.add_argument("--no-video", action="store_true", help="skip the mp4 (faster)")
    p.set_defaults(func=run)


def choose_policy() -> tuple[str, str | None, str]:
    """(policy name, checkpoint, note) for the demo."""
    if CHECKPOINT.is_file():
        try:
            from step_sim.policies import make_policy

            make_policy("step", buffer_size=3, checkpoint=str(CHECKPOINT))
            return "step", str(CHECKPOINT), f"policy: step ({CHECKPOINT.name})"
        except Exception as exc:  # noqa: BLE001 - any load failure -> documented fallback
            return "reorient-time", None, f"policy: reorient-time (step checkpoint failed: {exc})"
    return "reorient-time", None, f"policy: reorient-time ({CHECKPOINT} not found)"


def run(args: argparse.Namespace) -> int:
    from step_sim.commands._physics import play_and_write
    from step_sim.episodes import EpisodeSpec

    policy, checkpoint, note = choose_policy()
    cost = str(TABLE) if TABLE.is_file() else "assigned"
    out = Path(args.out)
    spec = EpisodeSpec(
        policy=policy,
        seed=args.seed,
        checkpoint=checkpoint,
        cost_model=cost,
        task=args.task,
        preference=DEMO_PREFERENCE,
        max_items=args.items,
        video=None if args.no_video else out / "demo.mp4",
    )
    print(
        f"demo: {note}; planning costs: {cost}; {args.items} items in {args.task}, "
        f"{spec.grid_bin.name} bin {'x'.join(map(str, spec.grid_bin.size))}"
    )
    play_and_write(spec, out)
    return 0

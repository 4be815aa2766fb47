"""`step-sim export RECORD --out bin.glb [--episode I]`: a packed bin as a glTF scene.

The record is validated first (a record that does not replay is refused, not drawn);
boxes are coloured by grasped face and surface (``step_sim.packing.export_gltf``).
"""

from __future__ import annotations

import argparse
from pathlib import Path

from step_sim.errors import ConfigError


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("export", help="write an episode record as a 3D glTF scene (.glb)")
    p.add_argument("record", type=Path, help="record JSON (one or {'episodes': [...]})")
    p.add_argument("--out", type=Path, required=True, help="output .glb")
    p.add_argument("--episode", type=int, default=0, help="which episode of the file (0-based)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from step_sim.files import check_writable
    from step_sim.packing import load_records, validate_record
    from step_sim.packing.export_gltf import export_glb

    if args.out.suffix.lower() != ".glb":
        raise ConfigError(f"--out must end in .glb, got {str(args.out)!r}")
    check_writable(args.out, "--out")
    records = load_records(args.record)
    if not 0 <= args.episode < len(records):
        raise ConfigError(
            f"--episode {args.episode} is not in {str(args.record)!r}; allowed: 0..{len(records) - 1}"
        )
    rec = records[args.episode]
    validate_record(rec)
    path = export_glb(rec, args.out)
    print(f"wrote {path}: {len(rec['placements'])} boxes")
    return 0

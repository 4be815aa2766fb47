"""`step-sim bench TARGET --json FILE`: benchmarks print JSON, never assert timings."""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from pathlib import Path

from step_sim.errors import unknown_name
from step_sim.files import check_writable, write_text

# target -> module exposing ``add_arguments(parser)`` (optional) and ``run(args) -> dict``
TARGETS = {
    "packing": "step_sim.packing.bench",
    "policy": "step_sim.rl.bench",
    "sim": "step_sim.sim.bench",
    "physics": "step_sim.bridge.bench",
    "dist": "step_sim.distributed.bench",
}


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("bench", help="run a benchmark and print JSON")
    p.add_argument("target", help=f"one of: {', '.join(TARGETS)}")
    p.add_argument("--json", type=Path, default=None, help="also write the JSON here")
    p.add_argument("--quick", action="store_true", help="shorter run (smoke test)")
    p.add_argument("--seed", type=int, default=0)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.target not in TARGETS:
        raise unknown_name("bench target", args.target, TARGETS)
    if args.json is not None:
        check_writable(args.json, "--json")
    module = importlib.import_module(TARGETS[args.target])
    result = module.run(args)
    text = json.dumps(result, indent=2, sort_keys=True, allow_nan=False)
    print(text)
    if args.json is not None:
        write_text(args.json, text + "\n")
    sys.stdout.flush()
    return 0

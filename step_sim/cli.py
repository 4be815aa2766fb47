"""The one step-sim command line.

Each subcommand lives in ``step_sim/commands/<name>.py`` with ``register(subparsers)``
(adds its parser and sets ``func``). Heavy imports (torch, mujoco) happen inside the
commands, so ``step-sim --help`` stays fast and the packing commands never load physics.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from step_sim.errors import StepSimError

# Subcommand modules, in help order. A module missing here is a bug, not a user error.
COMMANDS = (
    "episode",
    "evaluate",
    "validate",
    "export",
    "bench",
    "train",
    "pareto",
    "render",
    "reach_map",
    "calibrate",
    "demo",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="step-sim", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"step_sim.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"step_sim.commands.{name}":
                raise
            continue  # command not built yet
        module.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "buffer", 0) is None and not getattr(args, "sim", False):
        from step_sim.commands._packing_args import DEFAULT_BUFFER

        args.buffer = DEFAULT_BUFFER  # physics commands take k from their task
    try:
        result = args.func(args)
    except StepSimError as exc:
        print(f"step-sim {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # workers are closed by the commands' own cleanup
        print(f"step-sim {args.command}: interrupted", file=sys.stderr)
        return 130
    return int(result or 0)


if __name__ == "__main__":
    sys.exit(main())

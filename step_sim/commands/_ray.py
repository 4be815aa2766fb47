"""The ``--ray`` option that calibrate, evaluate --sim and train share."""

from __future__ import annotations

import argparse


def add_ray_argument(p: argparse.ArgumentParser, what: str) -> None:
    """``--ray local|ADDRESS``: run ``what`` on Ray (the optional extra 'dist')."""
    p.add_argument(
        "--ray",
        default=None,
        metavar="local|ADDRESS",
        help=f"run {what}: 'local' starts a cluster on this machine sized to the "
        "workers, ADDRESS joins a running one (optional extra 'dist')",
    )

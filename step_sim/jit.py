"""Optional numba: ``njit`` compiles where numba is importable and is a no-op otherwise
(``HAVE_NUMBA`` says which; ``STEP_SIM_NO_NUMBA`` set in the environment turns it off).
The compiled kernels (packing/_kernels.py, sim/_seal_kernel.py) each keep a numpy twin
that gives the same results, tested against each other.

Compiled kernels are cached (``cache=True``) in :func:`cache_dir`, a user cache folder,
never beside the installed package's sources (``__pycache__``: read-only or shared
installations, and a checkout's tree, stay as installed). ``NUMBA_CACHE_DIR`` set in the
environment wins; a cache folder that cannot be created leaves numba's own choice."""

from __future__ import annotations

import os
import tempfile


def cache_dir() -> str:
    """``$XDG_CACHE_HOME/step-sim/numba`` (default ``~/.cache/step-sim/numba``)."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "step-sim", "numba")


def _usable(folder: str) -> bool:
    try:
        os.makedirs(folder, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


if not os.environ.get("NUMBA_CACHE_DIR") and _usable(cache_dir()):
    os.environ["NUMBA_CACHE_DIR"] = cache_dir()  # before numba reads its configuration

try:  # pragma: no cover - exercised by whichever path is installed
    if os.environ.get("STEP_SIM_NO_NUMBA"):
        raise ImportError("disabled by STEP_SIM_NO_NUMBA")
    from numba import config as _config
    from numba import njit, prange

    if not _config.CACHE_DIR and os.environ.get("NUMBA_CACHE_DIR"):
        _config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]  # numba was imported first
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        def wrap(f):
            return f

        return wrap(args[0]) if args and callable(args[0]) else wrap

    prange = range


__all__ = ["HAVE_NUMBA", "cache_dir", "njit", "prange"]

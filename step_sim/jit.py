"""Optional numba: ``njit`` compiles where numba is importable and is a no-op otherwise
(``HAVE_NUMBA`` says which; ``STEP_SIM_NO_NUMBA`` set in the environment turns it off).
The compiled kernels (packing/_kernels.py, sim/_seal_kernel.py) each keep a numpy twin
that gives the same results, tested against each other."""

from __future__ import annotations

import os

try:  # pragma: no cover - exercised by whichever path is installed
    if os.environ.get("STEP_SIM_NO_NUMBA"):
        raise ImportError("disabled by STEP_SIM_NO_NUMBA")
    from numba import njit, prange

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        def wrap(f):
            return f

        return wrap(args[0]) if args and callable(args[0]) else wrap

    prange = range


__all__ = ["HAVE_NUMBA", "njit", "prange"]

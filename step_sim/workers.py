"""Worker processes that never outlive their parent.

Every pool of step-sim (training env workers, calibration trials, physics episodes)
calls :func:`die_with_parent` first thing in the child. On Linux the kernel then sends
the child SIGKILL the moment its parent exits, however it exits (``kill -9``, a crash,
the session ending): nothing is left running, and the parent's atomic writes mean
nothing is left half-written. The child also ignores SIGINT: Ctrl-C reaches the whole
process group, and the parent, which owns the results, stops and closes its workers
itself instead of every worker printing a traceback.

Elsewhere than Linux the pipe closing still ends an idle worker (``EOFError`` in its
receive loop); only the kernel signal is Linux-specific.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys

PR_SET_PDEATHSIG = 1
"""prctl(2) option: the signal a process gets when its parent dies (linux/prctl.h)."""


def die_with_parent(parent_pid: int | None = None) -> bool:
    """Arrange SIGKILL on the parent's death and ignore SIGINT; True if the kernel took it.

    ``parent_pid``: the pid the caller expects as parent. If the parent has already gone
    (the race between fork and this call), the child exits at once.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    armed = False
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0
        except (OSError, AttributeError):
            armed = False
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(1)
    return armed

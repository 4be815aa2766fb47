"""The one way step-sim writes a file: atomically, and only where it may.

Every record, summary, cost table, report, CSV, PNG and checkpoint goes through
:func:`atomic_writer`: the bytes go to a temporary file in the target's own folder, are
fsync'ed, and replace the target with ``os.replace`` (atomic on POSIX). A reader sees the
old file or the new one, never a truncated or half-written one, and a writer killed
mid-write leaves the old file intact (and at most a ``.<name>.*.tmp`` beside it).

:func:`check_writable` is the up-front check that commands run before any work starts,
so a read-only folder fails in one line instead of after an hour of episodes.
Pure standard library: the packing core may use it.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from step_sim.errors import ConfigError, RecordError


@contextlib.contextmanager
def atomic_writer(path: str | Path, mode: str = "w", newline: str | None = None) -> Iterator[IO]:
    """Open a temporary file beside ``path``; on a clean exit it replaces ``path``.

    ``mode`` is ``"w"`` (text, UTF-8) or ``"wb"``. On an exception the temporary file is
    removed and ``path`` is untouched.
    """
    if mode not in ("w", "wb"):
        raise ValueError(f"atomic_writer mode {mode!r}; allowed: w, wb")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        kwargs = {} if mode == "wb" else {"encoding": "utf-8", "newline": newline}
        with os.fdopen(fd, mode, **kwargs) as f:
            yield f
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_text(path: str | Path, text: str) -> Path:
    """Atomically write ``text`` (UTF-8) to ``path``."""
    with atomic_writer(path) as f:
        f.write(text)
    return Path(path)


def write_bytes(path: str | Path, data: bytes) -> Path:
    """Atomically write ``data`` to ``path``."""
    with atomic_writer(path, "wb") as f:
        f.write(data)
    return Path(path)


def write_json(path: str | Path, data: Any, indent: int | None = 2, **kwargs) -> Path:
    """Atomically write strict JSON (NaN and infinities are refused, not written)."""
    try:
        text = json.dumps(data, indent=indent, allow_nan=False, **kwargs)
    except ValueError:
        where = first_nonfinite(data, "data") or "a non-finite value"
        raise RecordError(f"refusing to write {str(path)!r}: {where} (not strict JSON)") from None
    return write_text(path, text + "\n")


def save_figure(fig, path: str | Path, **kwargs) -> Path:
    """Atomically save a matplotlib figure (format from the suffix)."""
    path = Path(path)
    fmt = kwargs.pop("format", path.suffix.lstrip(".") or "png")
    with atomic_writer(path, "wb") as f:
        fig.savefig(f, format=fmt, **kwargs)
    return path


def first_nonfinite(data: Any, where: str = "value") -> str | None:
    """Where the first NaN or infinity in nested dicts / lists is (None if nowhere)."""
    if isinstance(data, float):
        return None if math.isfinite(data) else f"{where} is {data}"
    if isinstance(data, dict):
        children = data.items()
    elif isinstance(data, list | tuple):
        children = enumerate(data)
    else:
        return None
    for key, value in children:
        found = first_nonfinite(value, f"{where}[{key!r}]")
        if found:
            return found
    return None


MAX_DEPTH = 64
"""Deepest nesting of arrays / objects :func:`read_json` accepts (the deepest step-sim
file, a physics record, nests 5 levels); deeper input is refused before any reader walks
it, so no check recurses past Python's limit."""


def _reject_constant(name: str):
    raise ValueError(f"{name} is not JSON (NaN and infinity are not allowed)")


def json_depth(data: Any) -> int:
    """Nesting depth of parsed JSON (a scalar is 0, ``[]`` and ``[1]`` are 1); iterative."""
    deepest, stack = 0, [(data, 0)]
    while stack:
        value, depth = stack.pop()
        if isinstance(value, dict):
            value = list(value.values())
        elif not isinstance(value, list):
            continue
        deepest = max(deepest, depth + 1)
        stack.extend((v, depth + 1) for v in value if isinstance(v, dict | list))
    return deepest


def parse_json(
    text: str,
    what: str,
    error: type[Exception] = RecordError,
    max_depth: int = MAX_DEPTH,
    allow_nan: bool = False,
):
    """Strict JSON from ``text`` (NaN / infinity refused unless ``allow_nan``: a
    measurement log's "not measured"; at most ``max_depth`` levels of nesting); ``error``
    names ``what`` and the problem in one line. The one JSON parser of step-sim:
    :func:`read_json` and the line-wise readers (calibration checkpoints) use it."""
    try:
        data = json.loads(text, parse_constant=None if allow_nan else _reject_constant)
    except RecursionError:
        raise error(f"{what} nests deeper than {max_depth} levels") from None
    except ValueError as exc:  # JSONDecodeError and the constants refused above
        raise error(f"{what} is not valid JSON: {exc}") from None
    if json_depth(data) > max_depth:
        raise error(f"{what} nests deeper than {max_depth} levels")
    return data


def read_json(path: str | Path, what: str, error: type[Exception] = RecordError):
    """Strict JSON from a UTF-8 file (:func:`parse_json`: no NaN, at most
    :data:`MAX_DEPTH` levels); ``error`` names the file and the problem in one line."""
    p = Path(path)
    if p.is_dir():
        raise error(f"{what} {str(p)!r} is a folder; expected a JSON file")
    try:
        text = p.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise error(f"{what} {str(p)!r} does not exist") from None
    except UnicodeDecodeError as exc:
        raise error(f"{what} {str(p)!r} is not UTF-8 text (byte {exc.start})") from None
    except OSError as exc:
        raise error(f"{what} {str(p)!r} cannot be read: {exc.strerror}") from None
    return parse_json(text, f"{what} {str(p)!r}", error)


def expect(value, field: str, kind, error: type[Exception] = RecordError):
    """``value`` if it has JSON type ``kind`` (a type or tuple; ``bool`` is never an
    ``int`` here), else ``error`` naming the field, the value and the type wanted."""
    kinds = kind if isinstance(kind, tuple) else (kind,)
    if isinstance(value, bool) and bool not in kinds or not isinstance(value, kinds):
        names = " or ".join(_JSON_NAMES.get(k, k.__name__) for k in kinds)
        raise error(f"{field} {_short(value)} must be {names}")
    return value


_JSON_NAMES = {dict: "an object", list: "a list", str: "a string", int: "an integer",
               float: "a number", bool: "true or false"}  # fmt: skip


def _short(value, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def nan_to_none(data: Any) -> Any:
    """``data`` with every NaN / infinity replaced by None (JSON null: "not measured").

    For measurement dumps (calibration trials) where a missing value is a fact to keep;
    records and tables that are validated must instead never hold one.
    """
    if isinstance(data, float):
        return data if math.isfinite(data) else None
    if isinstance(data, dict):
        return {k: nan_to_none(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [nan_to_none(v) for v in data]
    return data


def check_writable(path: str | Path, what: str = "output", overwrite: bool = True) -> Path:
    """Fail now, in one line, if ``path`` (a file to be written) cannot be written.

    Checks that the nearest existing ancestor folder is writable (the missing folders
    will be created there), that ``path`` is not a folder, and, with
    ``overwrite=False``, that it does not exist yet.
    """
    path = Path(path)
    if path.is_dir():
        raise ConfigError(f"{what} {str(path)!r} is a folder; expected a file path")
    if path.exists() and not overwrite:
        raise ConfigError(f"{what} {str(path)!r} exists; refusing to overwrite it")
    return check_writable_dir(path.parent, what)


def check_writable_dir(folder: str | Path, what: str = "output folder") -> Path:
    """Fail now if files cannot be created in ``folder`` (created later if missing)."""
    folder = Path(folder)
    probe = folder
    while not probe.exists():
        if probe.parent == probe:
            break
        probe = probe.parent
    if probe.exists() and not probe.is_dir():
        raise ConfigError(f"{what} {str(folder)!r}: {str(probe)!r} is a file, not a folder")
    try:  # a real probe: os.access says yes to root on a read-only mount
        fd, tmp = tempfile.mkstemp(prefix=".step-sim-probe.", dir=probe)
    except OSError as exc:
        raise ConfigError(
            f"{what} {str(folder)!r} is not writable ({str(probe)!r}: {exc.strerror})"
        ) from None
    os.close(fd)
    os.unlink(tmp)
    return folder

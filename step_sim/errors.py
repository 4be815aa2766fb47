"""The one error hierarchy of step-sim.

Every error a user can provoke (bad config, impossible item, unknown name, corrupt file,
unstable physics) derives from :class:`StepSimError`. Messages name the bad value and list
what is allowed; the CLI prints the message (no traceback) and exits non-zero.
"""

from __future__ import annotations

from collections.abc import Iterable


class StepSimError(Exception):
    """Base class of every error step-sim raises on purpose."""


class ConfigError(StepSimError, ValueError):
    """A malformed or out-of-range configuration value."""


class InvalidActionError(StepSimError, ValueError):
    """An action index that is out of range or masked (infeasible) in the current state."""


class InfeasibleItemError(StepSimError, ValueError):
    """An item that can never fit: non-positive dims, or larger than the bin in every face."""


class UnknownNameError(ConfigError, KeyError):
    """A name (policy, face, task, config, cost model) that is not registered."""

    def __str__(self) -> str:  # KeyError would repr() the message; keep it readable
        return str(self.args[0]) if self.args else ""


class RecordError(StepSimError, ValueError):
    """An episode record or cost table that is malformed or inconsistent."""


class CheckpointError(StepSimError):
    """A checkpoint that is missing, corrupt, or does not match the model/config."""


class SimulationError(StepSimError, RuntimeError):
    """Physics went wrong: instability, NaN state, or a box lost from the accounting."""


class ModelError(StepSimError):
    """An MJCF model that does not compile or misses a required element."""


def unknown_name(kind: str, name: object, allowed: Iterable[str]) -> UnknownNameError:
    """Build the standard 'unknown X' error that lists the valid names."""
    names = ", ".join(sorted(str(a) for a in allowed))
    return UnknownNameError(f"unknown {kind} {name!r}; allowed: {names}")


__all__ = [
    "StepSimError",
    "ConfigError",
    "InvalidActionError",
    "InfeasibleItemError",
    "UnknownNameError",
    "RecordError",
    "CheckpointError",
    "SimulationError",
    "ModelError",
    "unknown_name",
]

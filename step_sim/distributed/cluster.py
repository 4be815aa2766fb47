"""Connecting to Ray: a local cluster sized to this machine, or a running one.

``--ray local`` starts a single-node cluster in this process's session (loopback only,
no dashboard, ``num_cpus`` = the asked workers or the machine's cores); ``--ray ADDRESS``
(``host:port`` or ``ray://host:port``) connects to a running cluster, whose workers must
have step-sim installed (docs/cluster.md). Ray is the optional ``dist`` extra
(``pip install -e '.[dist]'``); without it every command runs as before and ``--ray``
says how to install it.
"""

from __future__ import annotations

import os

from step_sim.errors import ConfigError

RAY_RANGE = ">=2.60,<2.62"
"""The ray versions step-sim is tested with (pyproject's ``dist`` extra)."""


def import_ray():
    """The ray module, or a one-line ConfigError saying how to install it."""
    try:
        import ray
    except ImportError:
        raise ConfigError(
            f"--ray needs the optional extra: pip install -e '.[dist]' (ray{RAY_RANGE}), "
            "or make setup-dist"
        ) from None
    return ray


def connect(address: str, num_cpus: int | None = None):
    """Initialise ray for ``address`` ("local" or a cluster address) once per process."""
    if not isinstance(address, str) or not address:
        raise ConfigError(f"--ray {address!r}; allowed: local, HOST:PORT, ray://HOST:PORT")
    ray = import_ray()
    if ray.is_initialized():
        return ray
    env = {"env_vars": {"OMP_NUM_THREADS": "1", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}}
    try:
        if address == "local":
            ray.init(
                num_cpus=num_cpus or os.cpu_count(),
                include_dashboard=False,
                log_to_driver=False,
                _node_ip_address="127.0.0.1",
                runtime_env=env,
            )
        else:
            ray.init(address=address, log_to_driver=False, runtime_env=env)
    except (ConnectionError, RuntimeError, ValueError) as exc:
        raise ConfigError(f"--ray {address!r}: cannot connect ({exc})") from None
    return ray


def shutdown() -> None:
    """Disconnect (and stop a local cluster this process started)."""
    ray = import_ray()
    if ray.is_initialized():
        ray.shutdown()

"""`step-sim bench packing`: env decisions per second, against a naive reference.

A decision is one ``policy.act`` plus one ``env.step`` returning the full observation
(EMS, and placement proposals for all 5k item-faces x 2 rotations). Measured for the
random and reorient-space policies at buffers 1, 3, 5, on one core (single-threaded),
for: the env as shipped; the naive reference (:class:`~step_sim.packing.reference.NaiveEnv`:
brute-force position scans per item-face, EMS recomputed from scratch each step); and,
when numba is installed, the numpy fallback path. Same seeds for all, so all do the same
work (the paths give identical results, see tests). The ``whole_bin`` block: the shipped
env on the whole-bin grid (``step_sim.bins``) at buffers 3 and 5, with the grid's
placement and the physics tasks' tool-aware ones. Prints JSON; tests never assert it.
"""

from __future__ import annotations

import contextlib
import os
import platform
import time

import numpy as np

from step_sim.bins import WHOLE_BIN, grid_bin
from step_sim.packing import ems as ems_mod
from step_sim.packing import placement as placement_mod
from step_sim.packing._kernels import HAVE_NUMBA
from step_sim.packing.baselines import RandomPolicy, ReorientSpacePolicy
from step_sim.packing.env import PackingEnv
from step_sim.packing.reference import NaiveEnv

POLICIES = {"random": RandomPolicy, "reorient-space": ReorientSpacePolicy}
BUFFERS = (1, 3, 5)
TARGET = 5000.0
WHOLE_BIN_TARGET = 2000.0
"""Decisions per second at k = 5 on the whole-bin grid (``step_sim.bins``, 11 x 14 x 10
with its keep-out), one core: issue 34's floor."""
WHOLE_BIN_PLACEMENTS = ("heuristic", "heuristic-tool", "contact-tool")
"""Placement modules of the whole-bin rows: the grid's default (the target's) and, for
reference with a tenth of the decisions, the physics tasks' tool-aware variants."""


def _measure(env_cls, policy_cls, k: int, seed: int, decisions: int, **env_kw) -> dict:
    env = env_cls(buffer_size=k, **env_kw)
    policy = policy_cls()
    seeds = np.random.SeedSequence(seed).spawn(10_000)
    n, ep, elapsed, cpu = 0, 0, 0.0, 0.0
    while n < decisions:
        child = seeds[ep]
        obs, _ = env.reset(seed=int(child.generate_state(1)[0] >> 1))
        policy.reset(np.random.default_rng(child))
        done = False
        t0, c0 = time.perf_counter(), time.process_time()
        while not done and n < decisions:
            obs, _, term, trunc, _ = env.step(policy.act(env, obs, None))
            done = term or trunc
            n += 1
        elapsed += time.perf_counter() - t0
        cpu += time.process_time() - c0
        ep += 1
    return {
        "decisions": n,
        "episodes": ep,
        "seconds": round(elapsed, 4),
        "per_s": round(n / elapsed, 1),
        # on a shared machine the wall rate understates one core; CPU time does not
        "per_cpu_s": round(n / max(cpu, 1e-9), 1),
    }


@contextlib.contextmanager
def _numpy_path():
    """Temporarily run the numpy fallbacks instead of the numba kernels."""
    saved = ems_mod.HAVE_NUMBA, placement_mod.HAVE_NUMBA
    ems_mod.HAVE_NUMBA = placement_mod.HAVE_NUMBA = False
    try:
        yield
    finally:
        ems_mod.HAVE_NUMBA, placement_mod.HAVE_NUMBA = saved


def run(args) -> dict:
    quick = bool(getattr(args, "quick", False))
    seed = int(getattr(args, "seed", 0))
    n_fast, n_naive = (300, 30) if quick else (5000, 300)
    # warm up: load/compile the kernels outside the timed region
    _measure(PackingEnv, RandomPolicy, 5, seed + 1, 50)
    out: dict = {
        "bench": "packing",
        "quick": quick,
        "seed": seed,
        "numba": HAVE_NUMBA,
        "python": platform.python_version(),
        "numpy": np.__version__,
        "loadavg_1m_before": round(os.getloadavg()[0], 2),
        "target_decisions_per_s_buffer5": TARGET,
        "what": "policy.act + env.step with full observation, one core",
        "reference": "NaiveEnv: brute-force scan per item-face and rotation, EMS recomputed "
        "from scratch each step, no caching",
        "results": {},
    }
    for name, pol in POLICIES.items():
        rows = {}
        for k in BUFFERS:
            fast = _measure(PackingEnv, pol, k, seed, n_fast)
            naive = _measure(NaiveEnv, pol, k, seed, n_naive)
            row = {
                "env": fast,
                "naive": naive,
                "speedup_vs_naive": round(fast["per_s"] / naive["per_s"], 1),
            }
            if HAVE_NUMBA:
                with _numpy_path():
                    row["numpy_fallback"] = _measure(PackingEnv, pol, k, seed, n_fast // 5)
            rows[str(k)] = row
        out["results"][name] = rows
    # the other placement modules, for reference (not part of the target)
    for module in ("contact", "cem"):
        out[f"{module}_placement_buffer5"] = {
            name: _measure(PackingEnv, pol, 5, seed, n_fast, placement=module)
            for name, pol in POLICIES.items()
        }
    whole = grid_bin(WHOLE_BIN)
    out["whole_bin"] = {
        "bin": list(whole.size),
        "kept_out_cells": whole.kept_out_cells,
        "target_decisions_per_s_buffer5": WHOLE_BIN_TARGET,
        "results": {
            module: {
                name: {
                    str(k): _measure(
                        PackingEnv,
                        pol,
                        k,
                        seed,
                        n_fast,
                        placement=module,
                        bin_size=whole.size,
                        keep_out=whole.keep_out,
                    )  # fmt: skip
                    for k in (3, 5)
                }
                for name, pol in POLICIES.items()
            }
            for module in WHOLE_BIN_PLACEMENTS
        },
    }
    grid_rows = out["whole_bin"]["results"]["heuristic"]
    wb5 = [grid_rows[p]["5"]["per_s"] for p in POLICIES]
    wb5_cpu = [grid_rows[p]["5"]["per_cpu_s"] for p in POLICIES]
    out["whole_bin"]["buffer5_decisions_per_s_min"] = min(wb5)
    out["whole_bin"]["buffer5_decisions_per_cpu_s_min"] = min(wb5_cpu)
    out["whole_bin"]["meets_target"] = min(wb5) >= WHOLE_BIN_TARGET
    out["whole_bin"]["meets_target_cpu_time"] = min(wb5_cpu) >= WHOLE_BIN_TARGET
    b5 = [out["results"][p]["5"]["env"]["per_s"] for p in POLICIES]
    b5_cpu = [out["results"][p]["5"]["env"]["per_cpu_s"] for p in POLICIES]
    out["buffer5_decisions_per_s_min"] = min(b5)
    out["buffer5_decisions_per_cpu_s_min"] = min(b5_cpu)
    out["meets_target"] = min(b5) >= TARGET
    out["meets_target_cpu_time"] = min(b5_cpu) >= TARGET
    out["loadavg_1m_after"] = round(os.getloadavg()[0], 2)
    return out

"""`step-sim bench policy`: STEP decisions/s (batch 1 and 64) and MOPPO training
throughput (env steps/s) of the learner before and after its speed-ups, with 1 and 2 env
worker processes and 1 or 2 torch threads, measured in one run. Prints JSON; asserts
nothing."""

from __future__ import annotations

import contextlib
import tempfile
import time

import numpy as np
import torch


def _env_obs(n: int, buffer_size: int, n_ems: int, seed: int, features: bool = True) -> list[dict]:
    """Real mid-episode observations (random feasible play) for timing the network."""
    from step_sim.packing.env import PackingEnv

    rng = np.random.default_rng(seed)
    env = PackingEnv(buffer_size=buffer_size, n_ems=n_ems, face_features=features)
    out: list[dict] = []
    obs, _ = env.reset(seed=seed)
    while len(out) < n:
        out.append(obs)
        a = int(rng.choice(np.flatnonzero(obs["action_mask"])))
        obs, _, term, trunc, _ = env.step(a)
        if term or trunc or obs["action_mask"].sum() == 0:
            obs, _ = env.reset(seed=int(rng.integers(2**31)))
    return out


def _decisions_per_s(net, obs: list[dict], batch: int, seconds: float) -> float:
    from step_sim.rl.features import obs_to_tensors, stack_obs

    pref = np.tile(np.array([[0.95, 0.05]], np.float32), (batch, 1))
    chunks = [stack_obs(obs[i : i + batch]) for i in range(0, len(obs) - batch + 1, batch)]
    with torch.no_grad():  # warm-up: the first calls pay one-time dispatch/allocation costs
        for c in chunks[:20]:
            net(obs_to_tensors(c, pref))
    n, t0 = 0, time.perf_counter()
    with torch.no_grad():
        while time.perf_counter() - t0 < seconds:
            for c in chunks:
                net(obs_to_tensors(c, pref))
                n += batch
    return n / (time.perf_counter() - t0)


def model_mflop(net, obs: list[dict]) -> dict:
    """Floating-point work of ``net`` per sample (MFLOP) on a batch of ``obs``: one forward,
    and one forward + backward of a policy-and-value loss (torch's FLOP counter: matmuls
    and attention, the bulk of it)."""
    from torch.utils.flop_counter import FlopCounterMode

    from step_sim.rl.features import obs_to_tensors, stack_obs

    batch = obs_to_tensors(stack_obs(obs), np.full((len(obs), 2), 0.5, np.float32))
    with FlopCounterMode(display=False) as fc, torch.no_grad():
        net(batch)
    fwd = fc.get_total_flops()
    with FlopCounterMode(display=False) as fc:
        logits, values = net(batch)
        logits = torch.where(torch.isinf(logits), torch.zeros_like(logits), logits)
        (logits.logsumexp(-1).sum() + values.sum()).backward()
    net.zero_grad(set_to_none=True)
    n = len(obs) * 1e6
    return {"forward": round(fwd / n, 2), "forward_backward": round(fc.get_total_flops() / n, 2)}


def matmul_gflop_per_s(n: int = 1024, seconds: float = 1.0) -> float:
    """This CPU's dense float32 matmul rate on one thread (an n x n by n x n product): the
    ceiling the network's small matmuls work under."""
    a, b = torch.randn(n, n), torch.randn(n, n)
    a @ b  # warm-up
    runs, t0 = 0, time.perf_counter()
    while time.perf_counter() - t0 < seconds:
        a @ b
        runs += 1
    return 2 * n**3 * runs / (time.perf_counter() - t0) / 1e9


TRAINING_ROWS = (  # (legacy, workers, sgd_threads, rollout_threads)
    (True, 2, 1, 1),  # the figure before the speed-ups, at the old defaults
    (True, 2, 2, 2),
    (False, 1, 1, 1),
    (False, 2, 1, 1),
    (False, 2, 2, 1),
    (False, 2, 2, 2),
)
"""Training-throughput rows. ``legacy``: the learner as it was before its speed-ups, i.e.
``nn.MultiheadAttention``'s own forward, the eager module for acting and the per-tensor
Adam loop; otherwise the written-out attention, the acting trace and the fused Adam."""


def _train_throughput(
    workers: int, updates: int, seed: int, sgd_threads: int = 1, rollout_threads: int = 1,
    legacy: bool = False,
) -> dict:  # fmt: skip
    from step_sim.rl.configs import get_config
    from step_sim.rl.networks import module_attention
    from step_sim.rl.train import Trainer

    cfg = get_config("step-cpu")
    cfg.seed, cfg.workers, cfg.bc_updates, cfg.ppo_updates = seed, workers, 0, updates + 1
    cfg.sgd_threads, cfg.rollout_threads = sgd_threads, rollout_threads
    swap = module_attention() if legacy else contextlib.nullcontext()
    with tempfile.TemporaryDirectory() as tmp, swap:
        cfg.checkpoint_every = 10**9
        tr = Trainer(cfg, tmp)
        if legacy:
            tr.acting_net = tr.net
            tr.opt = torch.optim.Adam(tr.net.parameters(), lr=cfg.lr, foreach=False)
        try:
            tr.train_one()  # warm-up (worker start, first allocations)
            steps0, t0 = tr.env_steps, time.perf_counter()
            for _ in range(updates):
                tr.train_one()
            dt = time.perf_counter() - t0
            steps = tr.env_steps - steps0
        finally:
            tr.close()
    return {"legacy": legacy, "workers": workers, "sgd_threads": sgd_threads,
            "rollout_threads": rollout_threads, "env_steps": steps,
            "seconds": round(dt, 3),
            "env_steps_per_s": round(steps / dt, 1)}  # fmt: skip


def run(args) -> dict:
    from step_sim.rl.configs import get_config
    from step_sim.rl.networks import StepNet

    torch.set_num_threads(1)
    quick = bool(getattr(args, "quick", False))
    seed = int(getattr(args, "seed", 0))
    seconds = 0.5 if quick else 3.0
    obs = _env_obs(128, 5, 30, seed)
    import os

    result: dict = {
        "torch_threads": 1,
        "buffer_size": 5,
        "preference": [0.95, 0.05],
        "cpu_count": os.cpu_count(),
        "load_avg_1min_at_start": round(os.getloadavg()[0], 2),  # shared machine: context
    }
    from step_sim.packing.candidate_features import candidate_features

    # what the face_features observation adds per decision (the cost does not depend on
    # the height map's values, so a flat one stands in)
    t0 = time.perf_counter()
    for o in obs:
        candidate_features(np.zeros((10, 10), np.int64), o["item_faces"], o["action_mask"])
    result["face_features_ms_per_obs"] = round(1e3 * (time.perf_counter() - t0) / len(obs), 3)
    for name in ("step-cpu", "step-features", "paper"):
        cfg = get_config(name)
        torch.manual_seed(seed)
        net = StepNet(cfg.model).eval()
        o = obs if cfg.n_ems == 30 else _env_obs(128, 5, cfg.n_ems, seed)
        from step_sim.rl.features import obs_to_tensors, stack_obs
        from step_sim.rl.networks import traced

        fast = traced(net, obs_to_tensors(stack_obs(o[:2]), np.full((2, 2), 0.5, np.float32)))
        result[name] = {
            "d_model": cfg.model.d_model, "blocks": cfg.model.n_blocks, "n_ems": cfg.n_ems,
            "decisions_per_s_batch1_eager": round(_decisions_per_s(net, o, 1, seconds), 1),
            "decisions_per_s_batch64_eager": round(_decisions_per_s(net, o, 64, seconds), 1),
            "decisions_per_s_batch1": round(_decisions_per_s(fast, o, 1, seconds), 1),
            "decisions_per_s_batch64": round(_decisions_per_s(fast, o, 64, seconds), 1),
        }  # fmt: skip
    # the rows take turns, three rounds; each row reports its median round (the machine is
    # shared, so a burst of other load hits one round of a row, not the whole row)
    updates, rounds = (2, 1) if quick else (8, 3)
    runs = [[_train_throughput(w, updates, seed, sgd, roll, legacy)
             for legacy, w, sgd, roll in TRAINING_ROWS] for _ in range(rounds)]  # fmt: skip
    result["training"] = []
    for i in range(len(TRAINING_ROWS)):
        by_rate = sorted((run[i] for run in runs), key=lambda r: r["env_steps_per_s"])
        row = dict(by_rate[len(by_rate) // 2])
        row["env_steps_per_s_rounds"] = [run[i]["env_steps_per_s"] for run in runs]
        result["training"].append(row)
    old, best = result["training"][0], max(result["training"], key=lambda r: r["env_steps_per_s"])
    result["training_speedup_over_legacy"] = round(
        best["env_steps_per_s"] / old["env_steps_per_s"], 2
    )
    # the arithmetic of a MOPPO env step: the rollout's forward (plus the bootstrap's, one
    # per env per collect) and ppo_epochs forward + backward passes over its sample
    cfg = get_config("step-cpu")
    torch.manual_seed(seed)
    flops = model_mflop(StepNet(cfg.model), obs[:64])
    per_step = (
        flops["forward"] * (1 + 1 / cfg.rollout_steps) + cfg.ppo_epochs * flops["forward_backward"]
    )
    result["step-cpu"]["mflop_per_sample"] = flops
    result["training_mflop_per_env_step"] = round(per_step, 1)
    for row in result["training"]:
        row["gflop_per_s"] = round(row["env_steps_per_s"] * per_step / 1e3, 2)
    result["gflop_per_s_for_500_env_steps_per_s"] = round(500 * per_step / 1e3, 1)
    ceiling = matmul_gflop_per_s(seconds=0.3 if quick else 2.0)
    result["matmul_gflop_per_s_1024_one_thread"] = round(ceiling, 1)
    result["inference_note"] = (
        "batch1/batch64: the TorchScript trace StepPolicy uses; *_eager: plain module"
    )
    result["training_note"] = (
        "step-cpu config, MOPPO updates (collect 32 envs x 3 steps + 2 epochs SGD); legacy: "
        "nn.MultiheadAttention's forward, eager acting, per-tensor Adam (the code before)"
    )
    return result

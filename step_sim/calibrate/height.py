"""The table's target-height term, fitted on closed-loop episode actions.

The main trials place on the floor of an empty bin; episodes place onto stacks. For every
action of the given episode records that ended on target, the residual is the measured
seconds minus what the table (without a height block) plans for it: its face x surface
mean, mass class, low-box and slot terms. Ordinary least squares of the residual on the
target cell's height z gives ``offset + per_cell * z`` (``step_sim.packing.costs_height``);
least squares, because the planner sums expected seconds. Intervals: a bootstrap over
episodes (actions of one episode share its bin and its arm's history). Held out: K folds
of episodes, each fitted without its episodes, scored on them (RMSE and MAE, with and
without the term).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from step_sim.errors import RecordError
from step_sim.stats import percentile_bounds, resample

FOLDS = 5
"""Held-out folds of episodes."""


def height_rows(records: list[dict], table: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(z, residual seconds, episode index) of every on-target action of ``records``."""
    from step_sim.packing.costs import TableCost
    from step_sim.packing.items import Item

    cost = TableCost({k: v for k, v in table.items() if k != "height"})
    z, res, ep = [], [], []
    for e, rec in enumerate(records):
        sim = rec.get("sim") if isinstance(rec, dict) else None
        if not isinstance(sim, dict) or "actions" not in sim:
            raise RecordError(f"record {e} has no physics actions (sim.actions): not an episode")
        items = {it["id"]: it for it in rec["items"]}
        rotated = {p["item"]: p["rotated"] for p in rec["placements"]}
        for a in sim["actions"]:
            if a["outcome"] != "placed" or a["item"] not in rotated:
                continue
            it = items[a["item"]]
            item = Item(it["id"], tuple(it["dims"]), it["surfaces"])
            planned = cost.time_cost(item, a["face"], rotated[a["item"]], None, a.get("slot"))
            z.append(a["cell"][2])
            res.append(a["total_s"] - planned)
            ep.append(e)
    if len(set(z)) < 2:
        raise RecordError(f"{len(z)} on-target actions at {len(set(z))} heights: need two heights")
    return np.array(z, float), np.array(res, float), np.array(ep)


def _fit(z: np.ndarray, y: np.ndarray) -> np.ndarray:
    """(offset, per_cell) of the least-squares line."""
    return np.linalg.lstsq(np.c_[np.ones(len(z)), z], y, rcond=None)[0]


def _scores(r: np.ndarray) -> dict:
    return {"rmse_s": round(float(np.sqrt((r**2).mean())), 3),
            "mae_s": round(float(np.abs(r).mean()), 3)}  # fmt: skip


def fit_height(records: list[dict], table: dict, seed: int = 0) -> dict:
    """The ``height`` block fitted on ``records`` (closed-loop episodes) for ``table``."""
    z, y, ep = height_rows(records, table)
    coef = _fit(z, y)
    rng = np.random.default_rng(seed)
    n_ep = int(ep.max()) + 1
    rows_of = [np.flatnonzero(ep == e) for e in range(n_ep)]
    boot = []
    for eps in resample(n_ep, rng):  # whole episodes; a resample of one height fits no line
        idx = np.concatenate([rows_of[e] for e in eps])
        if len(np.unique(z[idx])) > 1:
            boot.append(_fit(z[idx], y[idx]))
    lo, hi = percentile_bounds(boot)
    fold = rng.permutation(n_ep) % FOLDS
    without, with_term = [], []
    for k in range(FOLDS):
        test = fold[ep] == k
        c = _fit(z[~test], y[~test])
        without.append(y[test])
        with_term.append(y[test] - (c[0] + c[1] * z[test]))
    return {
        "offset": round(float(coef[0]), 4),
        "per_cell": round(float(coef[1]), 4),
        "ci95": {
            "offset": [round(float(lo[0]), 4), round(float(hi[0]), 4)],
            "per_cell": [round(float(lo[1]), 4), round(float(hi[1]), 4)],
        },  # fmt: skip
        "n": int(len(y)),
        "episodes": n_ep,
        "heldout": {
            "folds": FOLDS,
            "without": _scores(np.concatenate(without)),
            "with": _scores(np.concatenate(with_term)),
        },  # fmt: skip
        "by_height": _by_height(z, y),
    }


def _by_height(z: np.ndarray, y: np.ndarray) -> list[dict]:
    """Per target height: actions and the residual's mean and median (seconds)."""
    return [
        {
            "z": int(h),
            "n": int((z == h).sum()),
            "mean_s": round(float(y[z == h].mean()), 3),
            "median_s": round(float(np.median(y[z == h])), 3),
        }  # fmt: skip
        for h in np.unique(z)
    ]


def episode_records(dirs: list[Path]) -> list[dict]:
    """Every stored episode (``e*.json``) under ``dirs``, in path order, each checked by
    ``validate_record`` (its physics block included) before any is used: one tampered
    or torn record refuses the fit, naming its file."""
    from step_sim.packing.records import load_records, validate_record

    paths = sorted(p for d in dirs for p in Path(d).rglob("e*.json"))
    if not paths:
        raise RecordError(f"no episode records (e*.json) under {', '.join(map(str, dirs))}")
    out = []
    for p in paths:
        for i, rec in enumerate(load_records(p)):
            try:
                validate_record(rec)
            except RecordError as exc:
                raise RecordError(f"--height-from {str(p)!r} episode {i}: {exc}") from None
            out.append(rec)
    return out


def height_block(dirs: list[Path], table: dict, seed: int = 0) -> dict:
    """:func:`fit_height` on the episodes under ``dirs``, with its ``source``."""
    from step_sim.calibrate.run import checkout_commit

    block = fit_height(episode_records(dirs), table, seed)
    block["source"] = {"stores": [str(d) for d in dirs], "seed": seed, "commit": checkout_commit()}
    return block


def height_report(block: dict) -> str:
    """The ``height`` block as markdown: coefficients, held-out scores, residual by height."""
    src, ho = block.get("source", {}), block["heldout"]
    lines = [
        "# Target-height term",
        "",
        f"{block['n']} on-target actions of {block['episodes']} closed-loop episodes "
        f"({', '.join(src.get('stores', []))}; commit {src.get('commit', '?')}). Residual: "
        "measured seconds minus the table's plan without the term; least squares on the "
        "target cell's height z (cells).",
        "",
        f"- offset {block['offset']:+.3f} s {block['ci95']['offset']}, per cell "
        f"{block['per_cell']:+.3f} s {block['ci95']['per_cell']} (95 % bootstrap over episodes)",
        f"- held out ({ho['folds']} folds of episodes): RMSE {ho['without']['rmse_s']} -> "
        f"{ho['with']['rmse_s']} s, MAE {ho['without']['mae_s']} -> {ho['with']['mae_s']} s",
        "",
        "| z | actions | mean residual s | median residual s |",
        "|---|---|---|---|",
    ]
    lines += [f"| {r['z']} | {r['n']} | {r['mean_s']:+.2f} | {r['median_s']:+.2f} |"
              for r in block["by_height"]]  # fmt: skip
    return "\n".join(lines) + "\n"


def write_height_outputs(table: dict, out) -> tuple:
    """Write ``table`` (with its ``height`` block) to ``out`` and its report beside it."""
    from step_sim.control.cost_table import write_table
    from step_sim.files import write_text

    out = Path(out)
    write_table(out, table)
    report = write_text(
        out.with_name(out.stem + "_height_report.md"), height_report(table["height"])
    )
    return out, report

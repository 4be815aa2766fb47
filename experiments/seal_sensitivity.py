"""How much the results hang on the seal model: a sensitivity study (issue 33).

The seal efficiencies of ``sim.gripper.SealModel`` (smooth 1.0, taped 0.45, labelled 0.33
of the ideal cup force) are estimates: no vendor or published figure for vacuum cups on
taped / plastic-wrapped and labelled cardboard was found. This script measures, at each
seal scale (default 0.7, 1.0, 1.3: the taped and labelled efficiencies times it,
``SealModel.scaled``; smooth stays the ideal seal),

* the suction rig's detach accelerations of the three reference cubes by their top face
  in every surface (``detach_table.detach_rows``);
* the drop-rate curve (``calibrate.drops.calibrate_drops``: ``--carries`` boxes per mass
  class carried by the top face at every level in every surface, load rule off, one
  attempt; no start-level certification);
* the cost table of a full calibration (``step_sim.calibrate.calibrate``, as ``step-sim
  calibrate --seal-scale X`` runs it; ``--trials`` boxes per face x mass class, the low
  boxes, start level 0);
* STEP-3's measured saving against ReorientSpace-3: ``--episodes`` paired closed-loop
  episodes of the store rows ``step-measured-slot`` and ``reorient-space``
  (``physics_store.row_spec``) on a cell whose gripper has the scaled seal
  (``EpisodeSpec.seal_scale``: the cell, its pick planner's load check and the grid's
  face mask read it). The planning tables stay the shipped ones (cost tables, start
  levels, drop floor): the planner is not told that the seal changed, so the question
  is whether the saving survives a seal 30 % off.

At scale 1.0 the shipped tables stand for the calibration and the drop curve
(``assets/costs/measured.json``, ``assets/costs/measured_drops.json``), and the episodes
are the first ``--episodes`` of ``--base-store`` (any it lacks are played into it with
``--play``, as ``physics_store`` plays its rows; a store whose ``meta.json`` names another
spec than this run's is named in the report's notes). Every measurement is cached under
``<out>/seal_sensitivity/`` (detach_s{scale}.json, drops_s{scale}.json with its trials
and report, measured_s{scale}.json with its trials and report, written as the command
writes them), and the episodes are stored resumably (``physics_store``: ``--store`` /
``<row>-s<scale>/e<index>.json``), so a rerun reuses what exists; ``--play 0`` only
tabulates what exists. Writes ``<out>/seal_sensitivity.md`` and ``.json``.

    python experiments/seal_sensitivity.py --episodes 10 --workers 2
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

import physics_store as store
from common import markdown_table, shown, write
from detach_table import REFERENCE_BOXES, SURFACES, detach_rows
from real_world_table import paired

from step_sim.files import check_writable_dir, read_json, write_json, write_text

SCALES = (0.7, 1.0, 1.3)
STEP_ROW = "step-measured-slot"
BASELINE = "reorient-space"
STUDY_ROWS = (STEP_ROW, BASELINE)
SHIPPED_TABLE = Path("assets/costs/measured.json")
"""The shipped cost table: the calibration at scale 1.0."""
SHIPPED_DROPS = Path("assets/costs/measured_drops.json")
"""The shipped table with the drop-rate curve: the curve at scale 1.0."""
COST_FACES = ("top", "front")
"""The faces whose per-surface seconds the report prints (the table holds every face)."""


def scale_name(scale: float) -> str:
    """``0.7`` -> ``"s0.7"`` (file and folder names)."""
    return f"s{float(scale):g}"


def parse_scales(text: str) -> tuple[float, ...]:
    """``"0.7,1.0,1.3"`` -> (0.7, 1.0, 1.3), each range-checked (``SealModel.scaled``)."""
    from step_sim.errors import ConfigError
    from step_sim.sim.gripper import check_seal_scale

    try:
        scales = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise SystemExit(f"--scales {text!r} must be numbers like 0.7,1.0,1.3") from None
    if len(set(scales)) != len(scales):
        raise SystemExit(f"--scales {text!r} repeats a scale")
    for s in scales:
        try:
            check_seal_scale(s)
        except ConfigError as exc:
            raise SystemExit(f"--scales: {exc}") from None
    return scales


def _cached(path: Path, what: str, expect: dict) -> dict | None:
    """The cached JSON at ``path`` (None: not there); a cache made with other settings
    (``expect``: source key -> value) stops the run in one line instead of mixing in."""
    if not path.is_file():
        return None
    data = read_json(path, what)
    source = data.get("source", {}) if isinstance(data, dict) else {}
    for key, value in expect.items():
        got = source.get(key, 1.0 if key == "seal_scale" else None)
        if got != value:
            raise SystemExit(
                f"{path}: cached {what} has {key} {got!r}, this run asks {value!r}: pass the "
                "same settings, or delete it to measure afresh"
            )
    return data


def detach(scale: float, cache: Path, play: bool) -> dict | None:
    """The detach rows of the reference cubes at ``scale`` (cached)."""
    path = cache / f"detach_{scale_name(scale)}.json"
    data = _cached(path, "detach table", {"seal_scale": scale})
    if data is None and play:
        t0 = time.time()
        rows = detach_rows(REFERENCE_BOXES, scale, log=lambda line: print(line, file=sys.stderr))
        data = {"source": {"seal_scale": scale, "wall_s": round(time.time() - t0, 1)},
                "rows": rows}  # fmt: skip
        write_json(path, data)
    return data


def drops(scale: float, args, cache: Path) -> tuple[dict | None, str]:
    """The drop-rate curve's block at ``scale`` and where it came from."""
    from step_sim.calibrate.drops import calibrate_drops, drop_report
    from step_sim.files import nan_to_none

    if scale == 1.0:
        return read_json(SHIPPED_DROPS, "cost table")["drops"], str(SHIPPED_DROPS)
    path = cache / f"drops_{scale_name(scale)}.json"
    expect = {"carries": args.carries, "seed": args.seed, "seal_scale": scale}
    block = _cached(path, "drop-rate curve", expect)
    if block is None and args.play:
        block, runs = calibrate_drops(args.carries, args.seed, args.workers,
                                      log=lambda m: print(m, file=sys.stderr),
                                      seal_scale=scale)  # fmt: skip
        trials = path.with_name(f"{path.stem}_trials.json")
        write_json(trials, nan_to_none([{**r, "dims": list(r["dims"])} for r in runs]), indent=1)
        write_text(path.with_name(f"{path.stem}_report.md"), drop_report(block))
        write_json(path, block)
    return block, shown(path)


def costs(scale: float, args, cache: Path) -> tuple[dict | None, str]:
    """The cost table at ``scale`` (a full calibration, cached; 1.0: the shipped one)."""
    from step_sim.calibrate import calibrate, write_outputs
    from step_sim.calibrate.checkpoint import checkpoint_path

    if scale == 1.0:
        return read_json(SHIPPED_TABLE, "cost table"), str(SHIPPED_TABLE)
    out = cache / f"measured_{scale_name(scale)}.json"
    expect = {"trials": args.trials, "seed": args.seed, "seal_scale": scale,
              "levels": [0], "low_trials": args.low_trials}  # fmt: skip
    table = _cached(out, "cost table", expect)
    if table is None and args.play:
        ckpt = checkpoint_path(out)
        table, results, _ = calibrate(
            args.trials, args.seed, args.workers, log=lambda m: print(m, file=sys.stderr),
            low_trials=args.low_trials, checkpoint=ckpt, resume=ckpt.exists(),
            seal_scale=scale,
        )  # fmt: skip
        write_outputs(table, results, out)
        ckpt.unlink(missing_ok=True)  # the table holds every trial now
    return table, shown(out)


def episodes(scale: float, args) -> tuple[dict[str, list[dict]], list[str]]:
    """The stored records of each study row at ``scale`` (played first with ``--play``),
    and notes on rows whose store holds episodes of another spec than this run's."""
    from dataclasses import replace

    where = args.base_store if scale == 1.0 else args.store
    out, notes = {}, []
    for row in STUDY_ROWS:
        folder = store.row_folder(row, scale)
        spec = store.row_spec(row, args.seed, args.max_items)
        spec = spec if scale == 1.0 else replace(spec, seal_scale=scale)
        meta = where / folder / "meta.json"
        if meta.is_file() and _spec_text(read_json(meta, "store meta").get("spec")) != _spec_text(
            repr(spec)
        ):
            notes.append(f"`{shown(where / folder)}` was played with another spec than "
                         f"this run's {spec!r}")  # fmt: skip
            print(f"warning: {notes[-1]}", file=sys.stderr)
        if args.play:
            store.play_missing(where, row, args.episodes, args.seed, args.workers,
                               args.max_items, seal_scale=scale)  # fmt: skip
        out[row] = store.load(where, folder, args.episodes)
    return out, notes


def _spec_text(text) -> str:
    """A stored spec's repr without the shipped seal's field (stores played before the
    field existed name no ``seal_scale``; the spec is the same)."""
    return re.sub(r", seal_scale=1\.0(?=[,)])", "", str(text))


def pooled_drops(block: dict) -> dict:
    """surface -> level -> {drops, carried} of the curve, pooled over the mass classes."""
    out = {}
    for surface, by_class in block["cells"].items():
        out[surface] = {}
        for lv in block["levels"]:
            cells = [by_class[cls][str(lv["index"])] for cls in by_class]
            out[surface][str(lv["index"])] = {
                "drops": sum(c["drops"] for c in cells),
                "carried": sum(c["carried"] for c in cells),
            }
    return out


def cost_cells(table: dict) -> dict:
    """face -> surface -> {mean, mean_ci, fail_rate, n} of :data:`COST_FACES`."""
    return {face: {SURFACES[int(cat)]: {k: cell[k] for k in ("mean", "mean_ci", "fail_rate", "n")}
                   for cat, cell in sorted(table["faces"][face].items())}
            for face in COST_FACES if face in table["faces"]}  # fmt: skip


def study(scale: float, args, cache: Path) -> dict:
    """Everything the report says of one scale."""
    from step_sim.bridge.metrics import physics_row
    from step_sim.sim.gripper import SealModel

    seal = SealModel.scaled(scale)
    res: dict = {"seal": {"smooth": seal.smooth, "taped": seal.taped, "labeled": seal.labeled}}
    res["detach"] = detach(scale, cache, bool(args.play))
    block, res["drops_from"] = drops(scale, args, cache)
    res["drops"] = None if block is None else pooled_drops(block)
    res["drop_levels"] = None if block is None else block["levels"]
    res["drops_source"] = None if block is None else block.get("source")
    table, res["costs_from"] = costs(scale, args, cache)
    res["costs"] = None if table is None else cost_cells(table)
    res["costs_source"] = None if table is None else table.get("source")
    recs, res["notes"] = episodes(scale, args)
    where = args.base_store if scale == 1.0 else args.store
    res["store"] = shown(where)
    res["rows"] = {}
    for row, rr in recs.items():
        if not rr:
            continue
        r = physics_row(rr, seed=args.seed)
        res["rows"][row] = {
            "folder": store.row_folder(row, scale),
            "episodes": r["episodes"],
            "decisions": r["decisions"],
            "placed_per_decision_pct": r["placed_per_decision_pct"],
            "on_target_pct": r["on_target_pct"],
            "lost_pct": r["lost_pct"],
            "util_on_target_pct": r["util_on_target_pct"],
            "commits": store.commits(where, store.row_folder(row, scale)),
        }
        scales = {rec["sim"].get("seal_scale", 1.0) for rec in rr}
        if scales != {scale}:  # a record says what seal it was played with
            raise SystemExit(f"{where}/{store.row_folder(row, scale)}: records of seal "
                             f"scale {sorted(scales)}, expected {scale:g}")  # fmt: skip
    res["vs_reorient_space"] = (
        paired(recs[STEP_ROW], recs[BASELINE], args.seed)
        if recs.get(STEP_ROW) and recs.get(BASELINE)
        else None
    )
    return res


def _iv(d: dict | None, f: str = ".1f") -> str:
    return "-" if d is None else f"{d['value']:{f}} [{d['lo']:{f}}, {d['hi']:{f}}]"


def _src(source: dict | None, keys) -> str:
    """`` (key value, ...)`` of a measurement's source, or that it is not measured yet."""
    if not source:
        return " (not measured yet)"
    return " (" + ", ".join(f"{k} {source[k]}" for k in keys if k in source) + ")"


def seal_table(results: dict) -> str:
    names = ("smooth", "taped", "labeled")
    rows = [[f"{s:g}", *(f"{r['seal'][k]:.3f}" for k in names)] for s, r in results.items()]
    return markdown_table(["scale", *names], rows)


def detach_table(results: dict) -> str:
    rows = []
    for s, r in results.items():
        if not r["detach"]:
            rows.append([f"{s:g}", "-", "-", *("-" for _ in SURFACES)])
        for d in r["detach"]["rows"] if r["detach"] else []:
            box = "x".join(map(str, d["dims"]))
            rows.append([f"{s:g}", box, f"{d['kg']:.2f}", *(f"{v:g}" for v in d["detach"])])
    return markdown_table(["scale", "box", "kg", *SURFACES.values()], rows)


def drop_table(results: dict) -> str:
    levels = next((r["drop_levels"] for r in results.values() if r["drop_levels"]), None)
    if not levels:
        return "(no drop-rate curve measured yet)\n"
    rows = []
    for s, r in results.items():
        for surface in SURFACES.values():
            cells = r["drops"][surface] if r["drops"] else None
            row = [f"{s:g}", surface]
            for lv in levels:
                c = cells[str(lv["index"])] if cells else None
                row.append(f"{c['drops']}/{c['carried']}" if c else "-")
            rows.append(row)
    head = ["scale", "surface", *(f"L{lv['index']} ({lv['a_tool']:g} m/s^2)" for lv in levels)]
    return markdown_table(head, rows)


def cost_table(results: dict) -> str:
    rows = []
    for s, r in results.items():
        for face in COST_FACES:
            cells = (r["costs"] or {}).get(face, {})
            row = [f"{s:g}", face]
            for surface in SURFACES.values():
                c = cells.get(surface)
                lo, hi = c["mean_ci"] if c else (None, None)
                row.append(
                    f"{c['mean']:.2f} [{lo:.2f}, {hi:.2f}], {100 * c['fail_rate']:.0f} %"
                    if c
                    else "-"
                )
            rows.append(row)
    return markdown_table(["scale", "face", *SURFACES.values()], rows)


def saving_table(results: dict) -> str:
    rows = []
    for s, r in results.items():
        vs, by_row = r["vs_reorient_space"], r["rows"]
        row = [f"{s:g}", str(vs["time_saved_pct"]["n"]) if vs else "0"]
        row += [_iv(vs["time_saved_pct"]), _iv(vs["util_lost_pts"])] if vs else ["-", "-"]
        for key in ("placed_per_decision_pct", "on_target_pct"):
            row += [_iv(by_row[name][key]) if name in by_row else "-" for name in STUDY_ROWS]
        rows.append(row)
    head = ["scale", "pairs", "time saved %", "util lost pts"]
    head += [f"{name} placed / decision %" for name in STUDY_ROWS]
    head += [f"{name} on target / action %" for name in STUDY_ROWS]
    return markdown_table(head, rows)


def report(results: dict, args) -> str:
    """The markdown report of :func:`study` per scale."""
    cmd = " ".join(["python experiments/seal_sensitivity.py", *sys.argv[1:]])
    drop_src = "; ".join(
        f"{s:g}: `{r['drops_from']}`" + _src(r["drops_source"], ("carries", "runs", "commit"))
        for s, r in results.items()
    )
    cost_src = "; ".join(
        f"{s:g}: `{r['costs_from']}`" + _src(r["costs_source"], ("n_trials", "commit"))
        for s, r in results.items()
    )
    stores = "; ".join(
        f"{s:g}: `{r['store']}` ("
        + (", ".join(f"{n}: {', '.join(v['commits']) or '?'}" for n, v in r["rows"].items())
           or "no episodes yet")
        + ")"
        for s, r in results.items()
    )  # fmt: skip
    notes = [n for r in results.values() for n in r["notes"]]
    text = f"""# Seal sensitivity (issue 33: seal factors without a source)

The seal efficiencies of `sim.gripper.SealModel` (smooth 1.0, taped 0.45, labelled 0.33 of
the ideal cup force) are estimates: no vendor or published figure for vacuum cups on taped /
plastic-wrapped or labelled cardboard was found. Each scale multiplies the taped and
labelled efficiencies (`SealModel.scaled`; smooth stays the ideal seal). At 1.0 the shipped
tables and the base store's episodes stand; the other scales are measured by this script.
The episodes plan with the shipped tables (cost tables, start levels, drop floor): only the
cell's seal changes, and with it what the cell's own grip checks read (the grid's face
mask, the pick planner's load check, the load rule's speed choice).

Command: `{cmd}`.

## Seal efficiencies

{seal_table(results)}
## Detach accelerations (m/s^2)

Suction rig, vertical lift, top face, six cups, bisected to 0.5 m/s^2 (80: still held at
the rig's cap; 0: not even a quasi-static lift holds).

{detach_table(results)}
## Drop-rate curve

Drops / carried, pooled over the mass classes (top face, load rule off, one attempt; the
per-class cells with Wilson intervals are in each source's JSON and report).

{drop_table(results)}
Sources: {drop_src}.

## Cost table

Mean seconds per action [95 % interval], fail rate, per face and surface (all mass
classes; start level 0, the load rule picks the carry's level).

{cost_table(results)}
Sources: {cost_src}.

## STEP-3 ({STEP_ROW}) against ReorientSpace-3

Paired closed-loop episodes (pack_buffer3, seed {args.seed}, up to {args.episodes} per row):
time saved in % of ReorientSpace-3's mean episode time and utilization lost in points,
95 % bootstrap intervals over the pairs (`real_world_table.paired`); placed per decision
and on target per action with Wilson intervals (`bridge.metrics.physics_row`).

{saving_table(results)}
Stores: {stores}.
"""
    if notes:
        text += "\nNotes: " + "; ".join(notes) + ".\n"
    return text


def main() -> None:
    from step_sim.calibrate.plan import DEFAULT_LOW_TRIALS
    from step_sim.errors import ConfigError

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--episodes", type=int, default=10, help="paired episodes per row and scale")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--carries", type=int, default=20, help="drop-curve boxes per mass class")
    ap.add_argument("--trials", type=int, default=20, help="calibration boxes per face x class")
    ap.add_argument("--low-trials", type=int, default=DEFAULT_LOW_TRIALS,
                    help="calibration low boxes per side face (the calibrate default)")  # fmt: skip
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--play", type=int, default=1, help="1: measure what is missing first; "
                    "0: tabulate what exists")  # fmt: skip
    ap.add_argument("--scales", default=",".join(f"{s:g}" for s in SCALES))
    ap.add_argument("--max-items", type=int, default=None, help="actions per episode (smoke)")
    ap.add_argument("--store", type=Path, default=Path("experiments/results/physics_runs_seal"),
                    help="episodes at the scales other than 1 (<row>-s<scale>/)")  # fmt: skip
    ap.add_argument("--base-store", type=Path,
                    default=Path("experiments/results/physics_runs_r23"),
                    help="episodes at scale 1 (<row>/)")  # fmt: skip
    ap.add_argument("--out", type=Path, default=Path("experiments/results"))
    args = ap.parse_args()
    scales = parse_scales(args.scales)
    for name in ("episodes", "workers", "carries", "trials"):
        if getattr(args, name) < 1:
            raise SystemExit(f"--{name} must be >= 1, got {getattr(args, name)}")
    if args.low_trials < 0:
        raise SystemExit(f"--low-trials must be >= 0, got {args.low_trials}")
    check_writable_dir(args.out, "--out")
    cache = args.out / "seal_sensitivity"
    cache.mkdir(parents=True, exist_ok=True)
    try:
        results = {s: study(s, args, cache) for s in scales}
    except ConfigError as exc:  # e.g. a calibration checkpoint of other code: one line
        raise SystemExit(str(exc)) from None
    write(args.out, "seal_sensitivity.md", report(results, args))
    write_json(args.out / "seal_sensitivity.json",
               {f"{s:g}": r for s, r in results.items()} | {"args": _args(args)})  # fmt: skip


def _args(args) -> dict:
    return {k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()}


if __name__ == "__main__":
    main()

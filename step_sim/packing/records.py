"""Episode records (schema ``step-sim.episode/1``): write, load, and re-check from JSON alone.

:func:`validate_record` replays a record on a fresh grid and raises RecordError naming the
first problem: missing/mistyped keys, unknown faces, a placement whose size does not match
its item's dims through the face mapping, an item that was not in the buffer window, a
position out of bounds, overlapping, floating or unsupported, an item placed twice, or
``utilization`` / ``total_time`` that do not match the placements (assigned costs are
recomputed from the surfaces; other cost models are summed from the placements).

Optional ``"removed"`` (physics episodes, ``PackingEnv.withdraw_last``): items that left
the buffer without being placed as planned, each ``{"item", "after", "block", "time_cost",
"reason"}``: it left after ``after`` placements, ``block`` is the grid obstacle
``[[x0, y0, z0], [x1, y1, z1]]`` it became (``null``: none, e.g. it left the bin), and its
``time_cost`` counts in ``total_time``; its volume does not count in ``utilization``.

Optional ``"obstacles"`` (physics episodes, ``PackingEnv.obstruct``): placed items that
physics moved after their placement, each ``{"item", "after", "block", "reason"}``: after
``after`` placements the block ``[[x0, y0, z0], [x1, y1, z1]]`` where the item really lies
became an obstacle; the item stays placed (its volume counts).

Optional ``"bin"`` (``step_sim.bins.BINS``) names the grid; it must match ``bin_size``
and ``"keep_out"``, the blocks of cells filled from the start (items rest on them, none
takes them). A record without ``"bin"`` is of the paper's bin or a custom grid.
"""

from __future__ import annotations

import math
from pathlib import Path

from step_sim.bins import BINS, keep_out_json
from step_sim.errors import ConfigError, InvalidActionError, RecordError
from step_sim.files import first_nonfinite, read_json, write_json
from step_sim.packing.bin import BinState
from step_sim.packing.costs import AssignedCost
from step_sim.packing.end_rules import END_RULES
from step_sim.packing.faces import FACES, placed_size
from step_sim.packing.items import Item
from step_sim.packing.preference import check_preference
from step_sim.packing.records_sim import check_block_fits, check_sim

RECORD_SCHEMA = "step-sim.episode/1"
_KEYS = {
    "bin_size": list,
    "buffer_size": int,
    "seed": int,
    "policy": str,
    "preference": list,
    "cost_model": dict,
    "items": list,
    "placements": list,
    "utilization": (int, float),
    "total_time": (int, float),
}
_TOL = 1e-6
COST_MODELS = ("assigned", "table", "measured")
"""``cost_model.name`` of a record: the paper's costs, a calibrated table, or the
measured seconds of a physics episode (which then needs its ``sim`` block)."""


def _fail(i: int | None, msg: str):
    where = "" if i is None else f"placement {i}: "
    raise RecordError(f"invalid episode record: {where}{msg}")


def _check_item(j: int, it) -> Item:
    if not isinstance(it, dict) or not {"id", "dims", "surfaces"} <= set(it):
        _fail(None, f"items[{j}] must have 'id', 'dims', 'surfaces'")
    dims = it["dims"]
    if (
        not isinstance(dims, list)
        or len(dims) != 3
        or any(not isinstance(d, int) or isinstance(d, bool) or d <= 0 for d in dims)
    ):
        _fail(None, f"items[{j}] dims {dims!r} must be three positive integers")
    surf = it["surfaces"]
    if (
        not isinstance(surf, dict)
        or set(surf) != set(FACES)
        or any(not _is_int(v) or v not in (0, 1, 2) for v in surf.values())
    ):
        _fail(None, f"items[{j}] surfaces {surf!r} must map each of {FACES} to 0, 1 or 2")
    if not _is_int(it["id"]):
        _fail(None, f"items[{j}] id {it['id']!r} must be an integer")
    return Item(it["id"], tuple(dims), dict(surf))


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _check_end_rule(env) -> None:
    """The record's ``env.end_rule`` names a known rule (absent: ``none-fits``)."""
    if env is None:
        return
    if not isinstance(env, dict):
        _fail(None, f"key 'env' has type {type(env).__name__}")
    rule = env.get("end_rule", END_RULES[0])
    if rule not in END_RULES:
        _fail(None, f"env.end_rule {rule!r}; allowed: {', '.join(END_RULES)}")


def validate_record(rec: dict) -> None:
    """Raise RecordError if ``rec`` is not a consistent ``step-sim.episode/1`` record."""
    if not isinstance(rec, dict):
        _fail(None, f"expected a JSON object, got {type(rec).__name__}")
    bad = first_nonfinite(rec, "record")
    if bad:
        _fail(None, f"{bad}: NaN and infinity are not allowed anywhere")
    if rec.get("schema") != RECORD_SCHEMA:
        _fail(None, f"schema must be {RECORD_SCHEMA!r}, got {rec.get('schema')!r}")
    for key, typ in _KEYS.items():
        if key not in rec:
            _fail(None, f"missing key {key!r}")
        if not isinstance(rec[key], typ) or isinstance(rec[key], bool):
            _fail(None, f"key {key!r} has type {type(rec[key]).__name__}")
    try:
        bin_ = BinState(tuple(rec["bin_size"]))
    except Exception as exc:
        _fail(None, f"bin_size {rec['bin_size']!r}: {exc}")
    _check_bin(rec, bin_)
    k = rec["buffer_size"]
    if k < 1:
        _fail(None, f"buffer_size {k} must be >= 1")
    pref = rec["preference"]
    if len(pref) != 2 or not all(
        isinstance(w, int | float) and not isinstance(w, bool) for w in pref
    ):
        _fail(None, f"preference {pref!r} must be two numbers [w_space, w_time]")
    try:
        check_preference(pref)
    except ConfigError as exc:
        _fail(None, str(exc))
    model = rec["cost_model"].get("name")
    if model not in COST_MODELS:
        _fail(None, f"cost_model name {model!r}; allowed: {', '.join(COST_MODELS)}")
    if "checkpoint" in rec:
        _check_checkpoint(rec["checkpoint"])
    _check_end_rule(rec.get("env"))
    items = [_check_item(j, it) for j, it in enumerate(rec["items"])]
    if [it.id for it in items] != list(range(len(items))):
        _fail(None, "item ids must be 0, 1, 2, ... in stream order")
    removed = rec.get("removed", [])
    if not isinstance(removed, list):
        _fail(None, f"key 'removed' has type {type(removed).__name__}")
    n_left = len(rec["placements"]) + len(removed)
    if len(items) > k + n_left:
        _fail(
            None,
            f"{len(items)} items entered, but a {k}-buffer with {len(rec['placements'])} "
            f"placements and {len(removed)} removed items admits at most {k + n_left}",
        )
    recompute = rec["cost_model"].get("name") == "assigned"
    cost_model = AssignedCost()
    placed: set[int] = set()
    total = 0.0
    n_pl = len(rec["placements"])
    events = sorted(range(len(removed)), key=lambda j: _removed_after(j, removed[j], n_pl))
    queue = [removed[j] | {"_j": j} for j in events]
    obstacles = rec.get("obstacles", [])
    if not isinstance(obstacles, list):
        _fail(None, f"key 'obstacles' has type {type(obstacles).__name__}")
    order = sorted(
        range(len(obstacles)), key=lambda j: _removed_after(j, obstacles[j], n_pl, "obstacles")
    )
    moved = [obstacles[j] | {"_j": j} for j in order]

    def withdraw_until(n: int) -> float:
        spent = 0.0
        while queue and queue[0]["after"] <= n:
            r = queue.pop(0)
            spent += _apply_removed(r, items, placed, k, bin_)
        while moved and moved[0]["after"] <= n:
            _apply_obstacle(moved.pop(0), items, placed, bin_)
        return spent

    for i, p in enumerate(rec["placements"]):
        total += withdraw_until(i)
        if not isinstance(p, dict) or not {
            "item",
            "face",
            "rotated",
            "position",
            "size",
            "time_cost",
        } <= set(p):
            _fail(i, "needs 'item', 'face', 'rotated', 'position', 'size', 'time_cost'")
        iid, face = p["item"], p["face"]
        if not isinstance(p["rotated"], bool):
            _fail(i, f"rotated {p['rotated']!r} must be true or false")
        pos = p["position"]
        if not isinstance(pos, list) or len(pos) != 3 or not all(_is_int(c) for c in pos):
            _fail(i, f"position {pos!r} must be three integers [x, y, z]")
        if face not in FACES:
            _fail(i, f"unknown face {face!r}; allowed: {', '.join(FACES)}")
        if not _is_int(iid) or not 0 <= iid < len(items):
            _fail(i, f"item {iid!r} is not in 'items'")
        if iid in placed:
            _fail(i, f"item {iid} is placed twice")
        _check_in_window(iid, items, placed, k, i, "")
        want = placed_size(items[iid].dims, face, p["rotated"])
        if not isinstance(p["size"], list) or list(want) != p["size"]:
            _fail(
                i,
                f"size {p['size']} does not match item dims {list(items[iid].dims)} by face "
                f"{face!r} (rotated={p['rotated']}): expected {list(want)}",
            )
        try:
            bin_.place(want, tuple(p["position"]))
        except (InvalidActionError, TypeError, ValueError) as exc:
            _fail(i, str(exc))
        cost = p["time_cost"]
        if not isinstance(cost, int | float) or isinstance(cost, bool) or not math.isfinite(cost):
            _fail(i, f"time_cost {cost!r} must be a finite number >= 0")
        if cost < 0:
            _fail(i, f"time_cost {cost!r} must be >= 0 (seconds or cost units)")
        if recompute:
            c = cost_model.time_cost(items[iid], face)
            if abs(c - p["time_cost"]) > _TOL:
                _fail(i, f"time_cost {p['time_cost']} but assigned cost is {c}")
        total += float(p["time_cost"])
        placed.add(iid)
    total += withdraw_until(n_pl)
    try:
        check_sim(rec, [it.dims for it in items], rec["placements"], removed)
    except RecordError as exc:  # the checks' own messages, under this function's prefix
        msg = str(exc)
        _fail(None, msg.removeprefix("invalid episode record: "))
    if abs(bin_.utilization - rec["utilization"]) > _TOL:
        _fail(None, f"utilization {rec['utilization']} but placements give {bin_.utilization}")
    if abs(total - rec["total_time"]) > 1e-6 * max(1.0, abs(total)):
        _fail(None, f"total_time {rec['total_time']} but placements sum to {total}")


def _removed_after(j: int, r, n_placements: int, key: str = "removed") -> int:
    where = f"{key}[{j}]"
    need = ("item", "after", "block", "time_cost")[: 4 if key == "removed" else 3]
    if not isinstance(r, dict) or not set(need) <= set(r):
        _fail(None, f"{where} needs {', '.join(repr(n) for n in need)}")
    a = r["after"]
    if not isinstance(a, int) or isinstance(a, bool) or not 0 <= a <= n_placements:
        _fail(None, f"{where} after {a!r} must be an integer in 0..{n_placements}")
    return a


def _check_in_window(iid: int, items: list[Item], consumed: set[int], k: int, i, where: str):
    """The buffer holds the first ``k`` items of the stream not yet placed or removed: an
    entry (placement ``i``, or the named ``where``) may take only one of them."""
    window = [it.id for it in items if it.id not in consumed][:k]
    if iid not in window:
        _fail(i, f"{where}item {iid} was not in the buffer window {window}")


def _apply_removed(r: dict, items: list[Item], consumed: set[int], k: int, bin_) -> float:
    """Check one ``removed`` entry against the replay so far and apply its obstacle."""
    where = f"removed[{r['_j']}]"
    iid = r["item"]
    if not _is_int(iid) or not 0 <= iid < len(items):
        _fail(None, f"{where} item {iid!r} is not in 'items'")
    if iid in consumed:
        _fail(None, f"{where} item {iid} is placed or removed twice")
    _check_in_window(iid, items, consumed, k, None, f"{where} ")
    block = r["block"]
    if block is not None:
        _check_block(block, items[iid].dims, bin_, where)
    cost = r["time_cost"]
    if not isinstance(cost, int | float) or isinstance(cost, bool) or not math.isfinite(cost):
        _fail(None, f"{where} time_cost {cost!r} must be a finite number >= 0")
    if cost < 0:
        _fail(None, f"{where} time_cost {cost!r} must be >= 0")
    consumed.add(iid)
    return float(cost)


def _apply_obstacle(o: dict, items: list[Item], placed: set[int], bin_) -> None:
    """Check one ``obstacles`` entry (its item placed before it) and apply its block."""
    where = f"obstacles[{o['_j']}]"
    if not _is_int(o["item"]) or o["item"] not in placed:
        _fail(None, f"{where} item {o['item']!r} was not placed before it")
    _check_block(o["block"], items[o["item"]].dims, bin_, where)


def _check_bin(rec: dict, bin_: BinState) -> None:
    """The record's ``keep_out`` blocks (applied to ``bin_``) and its ``bin`` name: a named
    bin must be the registered one of that size and keep-out (``step_sim.bins.BINS``); a
    record without a name is of the paper's bin or a custom grid."""
    keep_out = rec.get("keep_out", [])
    if not isinstance(keep_out, list):
        _fail(None, f"key 'keep_out' has type {type(keep_out).__name__}")
    for block in keep_out:
        _apply_block(block, bin_, "keep_out")
    if "bin" not in rec:
        return
    name = rec["bin"]
    if name not in BINS:
        _fail(None, f"bin {name!r}; allowed: {', '.join(BINS)}")
    want = BINS[name]
    if list(rec["bin_size"]) != list(want.size) or keep_out != keep_out_json(want.keep_out):
        _fail(
            None,
            f"bin {name!r} is {list(want.size)} keeping out {keep_out_json(want.keep_out)}, "
            f"but the record has bin_size {rec['bin_size']} keeping out {keep_out}",
        )


def _apply_block(block, bin_, where: str) -> None:
    """A ``[[x0, y0, z0], [x1, y1, z1]]`` block inside the bin, applied to ``bin_``."""
    if (
        not isinstance(block, list)
        or len(block) != 2
        or not all(isinstance(c, list) and len(c) == 3 and all(map(_is_int, c)) for c in block)
    ):
        _fail(None, f"{where} block {block!r} must be [[x0, y0, z0], [x1, y1, z1]] integers")
    try:
        bin_.block(*block)
    except InvalidActionError as exc:
        _fail(None, f"{where} block {block!r}: {exc}")


def _check_block(block, dims, bin_, where: str) -> None:
    """:func:`_apply_block`, for a block that fits an item of ``dims``
    (``records_sim.check_block_fits``)."""
    _apply_block(block, bin_, where)
    check_block_fits(block, dims, bin_.size, where)


def _check_checkpoint(ck) -> None:
    """The record's ``checkpoint``: ``{"path": str, "sha256": 64 hex digits}``."""
    if (
        not isinstance(ck, dict)
        or not isinstance(ck.get("path"), str)
        or not isinstance(ck.get("sha256"), str)
        or len(ck["sha256"]) != 64
        or any(c not in "0123456789abcdef" for c in ck["sha256"])
    ):
        _fail(None, f"checkpoint {ck!r} must be {{'path': str, 'sha256': 64 hex digits}}")


def load_records(path: str | Path) -> list[dict]:
    """Records from a JSON file holding one record or ``{"episodes": [...]}``."""
    p = Path(path)
    return records_in(read_json(p, "record file"), p)


def records_in(data, p: Path) -> list[dict]:
    """:func:`load_records` of the parsed JSON ``data`` of file ``p``."""
    if isinstance(data, dict) and "episodes" in data:
        eps = data["episodes"]
        if not isinstance(eps, list):
            raise RecordError(f"{str(p)!r}: 'episodes' must be a list")
        return eps
    if isinstance(data, dict):
        return [data]
    raise RecordError(f"{str(p)!r}: expected a record or {{'episodes': [...]}}")


def write_record(path: str | Path, rec: dict | list[dict]) -> None:
    """Atomically write one record, or several as ``{"episodes": [...]}`` (strict JSON)."""
    data = {"episodes": rec} if isinstance(rec, list) else rec
    write_json(path, data, indent=1)

"""What one executed action measured, and physics-based suction-failure detection.

:class:`MeasuredAction` is exactly the per-action entry of a physics episode record's
``"sim"`` extras (docs/design.md, "Episode record"). :class:`GraspMonitor` decides from
simulated state, never from a coin flip, that a held box was lost: the box slipped
relative to the cups beyond a threshold, too few cups still touch it, or it no longer
moves with the tool.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields

import numpy as np

from step_sim.control._monitor_kernel import slip_turn_lag
from step_sim.control.outcome import Outcome, legacy_outcome, parse_outcome, status_text
from step_sim.errors import RecordError

_ROUNDED = ("reorient_s", "transport_s", "retry_s", "total_s", "settle_mm", "tilt_deg")


@dataclass
class MeasuredAction:
    """Times and outcome of one item-face action executed in physics."""

    item: int
    """Item id."""
    reorient_s: float = 0.0
    """Time beyond a top-face pick of the same placement (s): the timed wrist-reorientation
    segment, plus the staging regrasp when the face needs one."""
    transport_s: float = 0.0
    """Pick-up (suction on) to release of the successful attempt (s)."""
    retry_s: float = 0.0
    """First failed attempt's start to the successful attempt's start (s)."""
    retries: int = 0
    """Number of failed attempts."""
    total_s: float = 0.0
    """Approach start to release (s); return to home excluded."""
    settle_mm: float = 0.0
    """Box centre displacement from its planned grid pose after settling (mm)."""
    tilt_deg: float = 0.0
    """Angle between the box's settled up-axis and the planned one (deg)."""
    level: int = 0
    """Speed level of the successful attempt's loaded motion (0 = fastest)."""
    safety_factor: float = 0.0
    """Seal safety factor that level reaches (control/load.py; 0 = not computed)."""
    a_tool: float = 0.0
    """Tool acceleration bound (m/s^2) of the successful attempt's loaded motion (below
    the bottom rung's 0.95: a creep, ``speed.creep``; 0 = not placed)."""
    slowed: bool = False
    """A slip began during the successful attempt and the mover slowed down."""
    outcome: Outcome = Outcome.PLACED
    """How the action ended (set where it happened; the join may set ``OUTSIDE``)."""
    reason: str = ""
    """Free text beside the outcome ("" when placed)."""
    released: bool | None = None
    """The executor let go of the box at its target; None = ``outcome.released``."""
    attempts: list[Outcome] = field(default_factory=list)
    """Outcome of each failed attempt, in order (retries)."""

    def __post_init__(self) -> None:
        self.outcome = parse_outcome(self.outcome)
        self.attempts = [parse_outcome(a) for a in self.attempts]
        if self.released is None:
            self.released = self.outcome.released

    @property
    def status(self) -> str:
        """Legacy text: "placed", "placed: <reason>" or "failed: <reason>"."""
        return status_text(self.outcome, self.reason, self.released)

    def note(self, text: str) -> None:
        """Append ``text`` to the reason (the join adds where the box ended)."""
        self.reason = f"{self.reason} {text}".strip() if self.reason else text

    def to_record(self) -> dict:
        """The JSON-ready dict for ``record["sim"]["actions"]``."""
        out: dict = {"item": int(self.item)}
        for key in _ROUNDED:
            out[key] = round(float(getattr(self, key)), 4)
        out["retries"] = int(self.retries)
        out["level"] = int(self.level)
        out["safety_factor"] = round(float(self.safety_factor), 3)
        out["a_tool"] = round(float(self.a_tool), 4)
        out["slowed"] = bool(self.slowed)
        out["outcome"] = self.outcome.value
        out["reason"] = self.reason
        out["released"] = bool(self.released)
        out["attempts"] = [a.value for a in self.attempts]
        out["status"] = self.status
        return out

    @classmethod
    def from_record(cls, rec: dict) -> MeasuredAction:
        """Inverse of :meth:`to_record`; a pre-enum record (``status`` only) is read
        through :func:`~step_sim.control.outcome.legacy_outcome`."""
        if "item" not in rec:
            raise RecordError(f"action record without 'item': keys {sorted(rec)}")
        known = {f.name for f in fields(cls)}
        kw = {k: v for k, v in rec.items() if k in known}
        if "outcome" not in rec:
            status = str(rec.get("status", "placed"))
            kw["outcome"] = legacy_outcome(status)
            kw["reason"] = status.split(": ", 1)[1] if ": " in status else ""
            kw["released"] = status.startswith("placed")
        return cls(**kw)


@dataclass(frozen=True)
class FailureThresholds:
    """When a held box counts as lost."""

    slip_m: float = 0.06
    """Box displacement relative to the cups since the grasp (m). 60 mm is most of the
    80 mm cup-row pitch: a row of cups has left its sealed spots. (Held boxes also creep
    in MuJoCo's soft contacts while the arm swings, up to ~35 mm/s at the fastest level
    in this cell; a threshold at the lip radius flagged that creep as losses.)"""
    slip_rad: float = np.deg2rad(20.0)
    """Box rotation relative to the cups since the grasp (rad). A box on one row of cups
    (a narrow face) or far below the plate rocks a few degrees on the bellows under the
    carry's acceleration while every cup stays sealed (measured: 5-8 deg, then held to
    the place); a lip only leaves its sealed spot at a few times that. At 5 deg such
    boxes were declared lost and let go in the air."""
    onset_rad: float = np.deg2rad(3.0)
    """Box rotation (rad) that counts as the onset of a loss: the mover slows down."""
    min_cups: int = 1
    """Fewest cups that must still touch the box."""
    lag_mps: float = 0.3
    """Box speed relative to the tool above which it no longer moves with it (m/s)."""
    patience: int = 10
    """Consecutive physics steps a symptom must persist (filters single-step contact
    flicker)."""
    onset_slip_m: float = 0.015
    """Slip (m) that counts as the onset of a loss: a quarter of ``slip_m``. Held boxes
    creep steadily in the soft contacts under a fast carry, and half of the placed
    calibration trials cross it (20 of 39 in one sample of 40, 12.8 s a trial against
    11.2 s with no slip onset, where peak creep reached 56 mm, near ``slip_m``). At 30 mm
    the creep of a light box carried at level 0 to a corner went on into a loss (lag
    0.35 m/s) that the override at 15 mm prevents (tests/control/test_executor.py), so
    the early threshold stays."""
    onset_lag_mps: float = 0.10
    """Box-to-tool speed (m/s) that counts as onset: three times the ~35 mm/s creep of a
    held box at the fastest level, a third of ``lag_mps``."""
    onset_patience: int = 5
    """Consecutive steps an onset symptom must persist."""


def relative_pose(p_tool, R_tool, p_box, R_box) -> tuple[np.ndarray, np.ndarray]:
    """Box pose expressed in the tool frame: (position, rotation matrix)."""
    R_tool = np.asarray(R_tool).reshape(3, 3)
    R_box = np.asarray(R_box).reshape(3, 3)
    return R_tool.T @ (np.asarray(p_box) - np.asarray(p_tool)), R_tool.T @ R_box


def rotation_angle(R: np.ndarray) -> float:
    """Angle (rad) of a rotation matrix."""
    c = (np.trace(np.asarray(R).reshape(3, 3)) - 1.0) / 2.0
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def tilt_angle(R_planned, R_actual) -> float:
    """Angle (deg) between the planned and the actual up (z) axis of the box."""
    z0 = np.asarray(R_planned).reshape(3, 3)[:, 2]
    z1 = np.asarray(R_actual).reshape(3, 3)[:, 2]
    return float(np.rad2deg(np.arccos(np.clip(abs(z0 @ z1), -1.0, 1.0))))


_SYMPTOMS = ("slip", "turn", "cups", "lag")
"""Loss symptoms :meth:`GraspMonitor.update` counts, in the order it checks them."""


class GraspMonitor:
    """Watches a held box step by step; ``update`` returns a failure reason or None."""

    def __init__(self, thresholds: FailureThresholds | None = None):
        self.th = thresholds or FailureThresholds()
        self._ref: tuple[np.ndarray, np.ndarray] | None = None
        self._count = [0] * len(_SYMPTOMS)
        """Consecutive steps each symptom (``_SYMPTOMS`` order) has been present."""
        self.max_slip_m = 0.0
        self.onset = False
        """Set once slip or lag passed the onset thresholds (the mover slows down)."""
        self._onset_count = 0

    def start(self, p_tool, R_tool, p_box, R_box) -> None:
        """Record the box-in-tool pose at the moment the grasp is established."""
        self._ref = tuple(
            np.ascontiguousarray(x, float) for x in relative_pose(p_tool, R_tool, p_box, R_box)
        )
        self._count = [0] * len(_SYMPTOMS)
        self.max_slip_m = 0.0
        self.onset = False
        self._onset_count = 0

    @property
    def reference(self) -> tuple[np.ndarray, np.ndarray]:
        """The box-in-tool pose (position, rotation) recorded by :meth:`start`."""
        if self._ref is None:
            raise RuntimeError("GraspMonitor.reference before start")
        return self._ref

    def update(self, p_tool, R_tool, p_box, R_box, n_cups: int, v_tool, v_box) -> str | None:
        """One physics step of a held box. Returns a reason once a symptom persists.

        ``v_tool`` is the velocity a rigidly held box centre would have (tool linear
        velocity plus the tool's angular velocity crossed with the lever arm).
        """
        ref_p, ref_R = self.reference
        # this runs every physics step of a carry: compiled (control/_monitor_kernel.py)
        f = np.ascontiguousarray
        slip, turn, lag = slip_turn_lag(
            f(p_tool, float), f(R_tool, float).reshape(3, 3), f(p_box, float),
            f(R_box, float).reshape(3, 3), ref_p, ref_R, f(v_tool, float), f(v_box, float),
        )  # fmt: skip
        return self.judge(slip, turn, lag, n_cups)

    def judge(self, slip: float, turn: float, lag: float, n_cups: int) -> str | None:
        """:meth:`update` from the step's slip (m) and turn (rad) of the box in the tool
        since :meth:`start`, its lag (m/s) behind a rigidly held box and the sealed cups
        (what ``PhysicsCell.carry_errors`` measures in one call)."""
        self.max_slip_m = max(self.max_slip_m, slip)
        early = (
            slip > self.th.onset_slip_m or lag > self.th.onset_lag_mps or turn > self.th.onset_rad
        )
        self._onset_count = self._onset_count + 1 if early else 0
        if self._onset_count >= self.th.onset_patience:
            self.onset = True
        th, count = self.th, self._count
        active = (slip > th.slip_m, turn > th.slip_rad, n_cups < th.min_cups, lag > th.lag_mps)
        for i, on in enumerate(active):
            count[i] = count[i] + 1 if on else 0
            if count[i] >= th.patience:
                # the text is formatted only for a symptom that persisted
                text = (
                    f"slip {slip * 1000:.0f} mm",
                    f"slip {np.rad2deg(turn):.0f} deg",
                    f"{n_cups} cups in contact",
                    f"box lags tool by {lag:.2f} m/s",
                )[i]
                return f"suction lost ({text})"
        return None

"""Six-cup vacuum gripper: per-cup adhesion whose strength follows the face's seal quality.

Geometry is in assets/suction_gripper/suction_gripper.xml (2 x 3 cups, pitch 70 x 80 mm,
lip diameter 40 mm, lip plane = ``suction_site`` 110 mm from the flange, +z out of the
cups). Each cup is a MuJoCo ``adhesion`` actuator on its lip body with gain dp * A =
75.4 N. The actuator only acts through contacts, and a cup whose centre is not over the
face leaks (``seal_limit``: the whole 40 mm lip must lie on the face, but for the few mm
the bellows lip may overhang), so cups off the face (small faces, off-centre grasps)
add nothing: fewer cups, weaker grip. A one-cell (76 mm) face holds one lip across its
width: one cup on a 1 x 1 face, one row of cups along a longer one.

Seal model: before every physics step `update_seal` looks at each cup's contacts with
boxes, recovers which face the cup touches from the contact normal, and sets the cup's
ctrl = vacuum command * SealModel.efficiency[category]. Detachment is then pure physics:
when inertial + gravity loads exceed what the adhesion (normal) and the friction it
creates (shear) can hold, the box slides or peels off. No random draws anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from dm_control import composer, mjcf

from step_sim.errors import ConfigError
from step_sim.sim._seal_kernel import HAVE_NUMBA, seal_kernel

GRIPPER_XML = (
    Path(__file__).resolve().parents[2] / "assets" / "suction_gripper" / "suction_gripper.xml"
)
N_CUPS = 6
CUP_RADIUS_M = 0.020
"""Cup lip radius (m)."""
CUP_PITCH_M = (0.070, 0.080)
"""Cup centre spacing along the plate's x and y (m)."""
CUP_POSITIONS = np.array([[x, y] for y in (-0.04, 0.04) for x in (-0.07, 0.0, 0.07)])
"""Cup centres in the suction_site frame (x, y), cup0..cup5."""
CUP_FORCE_N = 75.4
"""Ideal holding force per cup, dp * A = 60 kPa * pi * 0.02^2 (see the MJCF header)."""
TOOL_LENGTH_M = 0.110
"""Flange to cup lip plane (m)."""
LIP_OVERHANG_M = 0.004
"""How far the lip may overhang a face edge and still seal (the bellows lip is compliant).
A cup seals only when its lip lies on the face but for this much; a lip that hangs further
off leaks (vacuum-cup practice: the sealing lip must rest completely on the workpiece,
e.g. Schmalz's cup-selection guidance that the cup be smaller than the surface gripped).
Before, a cup counted as sealed with its *centre* up to 4 mm past the edge, i.e. with
almost half of its lip in the air: on one-cell faces the cups then pulled at the box's
edge, and such boxes slipped and tore off in the carry."""


def seal_limit(face_half):
    """Largest |offset| (m) of a cup centre from the face centre, per axis, at which the
    cup still seals on a face of half size ``face_half`` (scalar or array)."""
    return np.asarray(face_half, float) - CUP_RADIUS_M + LIP_OVERHANG_M


@dataclass(frozen=True)
class SealModel:
    """Fraction of the ideal cup force a seal achieves on each surface category.

    The three default values are estimates: no vendor or published figure for vacuum-cup
    holding on plain, taped / plastic-wrapped and labelled cardboard was found. How much
    the results hang on them is measured with the taped and labelled seals 30 % weaker and
    stronger (:meth:`scaled`, ``EpisodeSpec.seal_scale``, ``calibrate --seal-scale``):
    ``experiments/results/seal_sensitivity.md`` (``experiments/seal_sensitivity.py``).

    Chosen so that failures come from acceleration, not from static weight: the weakest
    seal still holds the heaviest box of the stream (5x5x5 cells, 12.4 kg, 122 N) on six cups (labeled: 6 x 75.4 N x 0.33 =
    149 N), so a slower transport always succeeds, while fast levels tear heavy boxes off.
    Detach accelerations (m/s^2) measured with `suction_rig.detach_acceleration`
    (vertical lift, top face, six cups, tol 0.5; 80 = still held at the rig's cap):

    ==============  ======  =====  =======
    box             smooth  taped  labeled
    ==============  ======  =====  =======
    3x3x3  2.6 kg   80      57.9   42.0
    4x4x4  6.3 kg   54.4    21.4   13.3
    5x5x5  12.4 kg  25.4    6.7    2.4
    ==============  ======  =====  =======

    (With the lip-box contact at equal solmix weights, before the lips took their own
    contact parameters: 80 / 51.9 / 37.6, 51.3 / 20.8 / 13.3, 24.5 / 6.7 / 2.4; the
    seal efficiencies and the cup force are unchanged. The weight-limited rows did not
    move; the stiffer contact holds the lighter boxes through more acceleration.)

    Order smooth > taped > labeled (the paper: smooth 3 s, taped/plastic 6 s, labeled
    10 s); the force is fixed, so heavier boxes need slower levels.
    """

    smooth: float = 1.0
    """Category 0, plain cardboard: the vacuum seals (small leaks through board are
    covered by the ejector)."""
    taped: float = 0.45
    """Category 1, tape / plastic film: the film lifts and wrinkles under the lip and
    leaks; the cup keeps under half of its vacuum."""
    labeled: float = 0.33
    """Category 2, paper label: the label peels from the board under the lip and leaks
    most; a third of the ideal force (still above the heaviest box's weight)."""

    def __post_init__(self) -> None:
        for name in ("smooth", "taped", "labeled"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ConfigError(f"seal efficiency {name}={v} outside [0, 1]")

    def efficiency(self, category: int) -> float:
        return (self.smooth, self.taped, self.labeled)[category]

    @classmethod
    def scaled(cls, factor: float) -> SealModel:
        """The default model with the taped and labelled efficiencies times ``factor``
        (smooth stays 1.0, the ideal seal); ``factor`` 1.0 is the default model. A factor
        that takes a scaled value out of [0, 1] is a one-line ``ConfigError`` naming the
        allowed range, (0, :func:`max_seal_scale`]."""
        factor = check_seal_scale(factor)
        if factor == 1.0:
            return cls()
        base = cls()
        return cls(
            smooth=base.smooth,
            taped=min(1.0, round(base.taped * factor, 12)),
            labeled=min(1.0, round(base.labeled * factor, 12)),
        )


SCALED_SURFACES = ("taped", "labeled")
"""The seals :meth:`SealModel.scaled` scales (smooth is the ideal seal, 1.0)."""


def max_seal_scale() -> float:
    """The largest factor :meth:`SealModel.scaled` takes: the one that brings the
    strongest scaled default seal (taped, 0.45) to 1.0."""
    base = SealModel()
    return 1.0 / max(getattr(base, name) for name in SCALED_SURFACES)


def check_seal_scale(factor) -> float:
    """``factor`` as a float when :meth:`SealModel.scaled` takes it: a finite number in
    (0, :func:`max_seal_scale`]; else a one-line ``ConfigError`` naming that range."""
    import math
    import numbers

    hi = max_seal_scale()
    ok = isinstance(factor, numbers.Real) and not isinstance(factor, bool)
    if ok:
        factor = float(factor)
        ok = math.isfinite(factor) and 0.0 < factor <= hi * (1 + 1e-12)
    if not ok:
        raise ConfigError(
            f"seal scale {factor!r} outside (0, {hi:.4g}]: the taped ({SealModel.taped}) and "
            f"labeled ({SealModel.labeled}) seal efficiencies times it must stay in [0, 1]"
        )
    return factor


class SuctionGripper(composer.Entity):
    """Plate with six adhesion cups; vacuum on/off and per-cup contact sensing."""

    def _build(self, name: str = "suction_gripper", seal: SealModel | None = None) -> None:
        self._mjcf_root = mjcf.from_path(str(GRIPPER_XML))
        self._mjcf_root.model = name
        self.seal = seal or SealModel()
        self.tool_site = self._mjcf_root.find("site", "suction_site")
        self.cup_bodies = [self._mjcf_root.find("body", f"cup{i}") for i in range(N_CUPS)]
        self.cup_geoms = [self._mjcf_root.find("geom", f"cup{i}_lip") for i in range(N_CUPS)]
        self.cup_sites = [self._mjcf_root.find("site", f"cup{i}_site") for i in range(N_CUPS)]
        self.vacuum_actuators = [
            self._mjcf_root.find("actuator", f"cup{i}_vacuum") for i in range(N_CUPS)
        ]
        self.camera = self._mjcf_root.find("camera", "gripper")
        self._vacuum = 0.0
        self._box_geoms: dict[int, object] = {}
        self._seal_box = np.full(N_CUPS, -1, int)
        self._seal_face = np.full(N_CUPS, -1, int)
        """Buffers :meth:`_seal_lookup` fills (per cup: box index, face index; -1 = none)."""
        self.compiled = True
        """Use the compiled seal lookup where numba is installed (False: the numpy one;
        both give the same result)."""

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    # ---- vacuum -------------------------------------------------------------------
    def set_vacuum(self, physics, on: bool) -> None:
        """Switch the vacuum; takes effect at the next `update_seal` (every physics step)."""
        self._vacuum = 1.0 if on else 0.0
        self._ctrl_dirty = True
        self.update_seal(physics)

    @property
    def vacuum(self) -> bool:
        return self._vacuum > 0

    def register_boxes(self, physics, boxes) -> None:
        """Map geom ids of the given Box entities so contacts can be attributed to faces."""
        self._boxes = list(boxes)
        ngeom = physics.model.ngeom
        self._box_of_geom = np.full(ngeom, -1, int)
        self._cup_of_geom = np.full(ngeom, -1, int)
        for k, b in enumerate(self._boxes):
            self._box_of_geom[int(physics.bind(b.geom).element_id)] = k
        for i, g in enumerate(self.cup_geoms):
            self._cup_of_geom[int(physics.bind(g).element_id)] = i
        self._box_geom_ids = np.array([physics.bind(b.geom).element_id for b in self._boxes], int)
        self._box_half = np.array([b.spec.size_m / 2 for b in self._boxes]).reshape(-1, 3)
        # seal efficiency per (box, face index in _FACE_ORDER)
        eff = [[self.seal.efficiency(b.spec.category(f)) for f in _FACE_ORDER] for b in self._boxes]
        self._box_eff = np.array(eff, float).reshape(-1, len(_FACE_ORDER))
        # the same with a zero last row and column, so that index -1 (no box, no face)
        # reads efficiency 0 in one lookup (update_seal runs before every physics step)
        self._box_eff_pad = np.pad(self._box_eff, ((0, 1), (0, 1)))
        self._cup_site_ids = np.array([physics.bind(s).element_id for s in self.cup_sites])
        self._act_ids = np.array([physics.bind(a).element_id for a in self.vacuum_actuators])
        self._box_geoms = {int(g): b for g, b in zip(self._box_geom_ids, self._boxes, strict=True)}
        m = physics.model.ptr
        self._box_tree = np.asarray(m.body_treeid[m.geom_bodyid[self._box_geom_ids]], int)
        self._ctrl_dirty = True

    # ---- contacts -----------------------------------------------------------------
    def _sealed(self, physics) -> tuple[np.ndarray, np.ndarray]:
        """(6,) box index and (6,) face index (_FACE_ORDER) each cup seals on; -1 = none.

        A cup seals on a box face when it touches it (within the 4 mm vacuum gap) and its
        lip lies on the face (``seal_limit``)."""
        box_i, face_i = self._seal_lookup(physics.data.ptr)
        return box_i.copy(), face_i.copy()

    def _seal_lookup(self, d) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_sealed` into the gripper's own buffers (valid until the next call; this
        runs before every physics step with the vacuum on), from the raw MjData.
        Vectorized over contacts, or compiled (``_seal_kernel``)."""
        box_i, face_i = self._seal_box, self._seal_face
        box_i.fill(-1)
        face_i.fill(-1)
        ncon = d.ncon
        if ncon == 0 or not len(self._box_geom_ids):
            return box_i, face_i
        con = d.contact
        if HAVE_NUMBA and self.compiled:
            seal_kernel(
                con.geom1[:ncon], con.geom2[:ncon], con.frame[:ncon], d.geom_xmat, d.geom_xpos,
                d.site_xpos, self._cup_of_geom, self._box_of_geom, self._box_geom_ids,
                self._cup_site_ids, self._box_half, CUP_RADIUS_M, LIP_OVERHANG_M,
                _FACE_OF_AXIS, box_i, face_i,
            )  # fmt: skip
            return box_i, face_i
        g1, g2 = con.geom1[:ncon], con.geom2[:ncon]
        cup1, cup2 = self._cup_of_geom[g1], self._cup_of_geom[g2]
        box1, box2 = self._box_of_geom[g1], self._box_of_geom[g2]
        # contact normal points geom1 -> geom2: outward from the box when the box is geom1
        a = (cup2 >= 0) & (box1 >= 0)
        b = (cup1 >= 0) & (box2 >= 0)
        sel = np.flatnonzero(a | b)
        if sel.size == 0:
            return box_i, face_i
        cup = np.where(a[sel], cup2[sel], cup1[sel])
        box = np.where(a[sel], box1[sel], box2[sel])
        n = con.frame[:ncon, :3][sel] * np.where(a[sel], 1.0, -1.0)[:, None]
        geom = self._box_geom_ids[box]
        rot = d.geom_xmat[geom].reshape(-1, 3, 3)
        # R^T v per contact, summed over j in order (einsum costs ~25 us a call here, and
        # this runs before every physics step)
        n_local = (rot * n[:, :, None]).sum(axis=1)
        axis = np.argmax(np.abs(n_local), axis=1)
        rows = np.arange(sel.size)
        sign = np.sign(n_local[rows, axis])
        face = _FACE_OF_AXIS[axis, (sign > 0).astype(int)]
        rel = d.site_xpos[self._cup_site_ids[cup]] - d.geom_xpos[geom]
        centre = (rot * rel[:, :, None]).sum(axis=1)
        slack = seal_limit(self._box_half[box]) - np.abs(centre)
        slack[rows, axis] = 1.0  # the normal axis is not a bound
        ok = np.flatnonzero(np.all(slack >= 0, axis=1))
        for k in ok.tolist():  # the first sealing contact of each cup
            c = cup[k]
            if box_i[c] < 0:
                box_i[c], face_i[c] = box[k], face[k]
        return box_i, face_i

    def cup_contacts(self, physics) -> list[tuple[object, str] | None]:
        """Per cup: (Box, face) it seals on, or None (see `_sealed`)."""
        box_i, face_i = self._sealed(physics)
        return [
            None if bi < 0 else (self._boxes[bi], _FACE_ORDER[fi])
            for bi, fi in zip(box_i, face_i, strict=True)
        ]

    def cup_contact_mask(self, physics) -> np.ndarray:
        """(6,) bool: cup i seals on a box face."""
        return self._sealed(physics)[0] >= 0

    def update_seal(self, physics) -> None:
        """Set each cup's adhesion ctrl from the vacuum command and the touched face."""
        ctrl = physics.data.ptr.ctrl
        if self._vacuum == 0:
            if self._ctrl_dirty:
                ctrl[self._act_ids] = 0.0
                self._ctrl_dirty = False
            return
        box_i, face_i = self._seal_lookup(physics.data.ptr)
        # a leaking cup (off the face, or on nothing: index -1, the zero pad) pulls nothing
        ctrl[self._act_ids] = self._vacuum * self._box_eff_pad[box_i, face_i]
        self._ctrl_dirty = True

    def adhesion_forces(self, physics) -> np.ndarray:
        """(6,) adhesion force (N) each cup actuator applies this step."""
        return np.array(physics.bind(self.vacuum_actuators).force, float)


_FACE_ORDER = ("top", "front", "back", "left", "right", "bottom")
"""Face index order used by the vectorized seal lookup."""
# face by (normal axis, sign > 0): x -> left/right, y -> front/back, z -> bottom/top
_FACE_OF_AXIS = np.array([[3, 4], [1, 2], [5, 0]])


def tool_transform() -> np.ndarray:
    """Flange -> suction_site transform (4x4) for numpy kinematics."""
    t = np.eye(4)
    t[2, 3] = TOOL_LENGTH_M
    return t

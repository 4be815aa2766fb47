"""Six-cup vacuum gripper: per-cup adhesion whose strength follows the face's seal quality.

Geometry is in assets/suction_gripper/suction_gripper.xml (2 x 3 cups, pitch 70 x 80 mm,
lip diameter 40 mm, lip plane = ``suction_site`` 110 mm from the flange, +z out of the
cups). Each cup is a MuJoCo ``adhesion`` actuator on its lip body with gain dp * A =
75.4 N. The actuator only acts through contacts, and a cup whose centre is not over the
face leaks (LIP_EDGE_TOLERANCE_M), so cups off the face (small faces, off-centre grasps)
add nothing: fewer cups, weaker grip. A one-cell (76 mm) face gets the two middle cups.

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
from step_sim.sim.boxes import FACE_NORMALS, face_from_normal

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
LIP_EDGE_TOLERANCE_M = 0.004
"""A cup seals only if its centre lies on the face, or at most this far past an edge (the
bellows lip is compliant); otherwise over half the lip hangs off the face and it leaks."""


@dataclass(frozen=True)
class SealModel:
    """Fraction of the ideal cup force a seal achieves on each surface category.

    Tuned against the motion layer's executor and speed ladder (step_sim.control), top-face
    picks from conveyor slot 0 into the bin, retry_limit 0, measured 22:00 UTC:

    ============  =====================  =====================  =====================
    box           smooth                 taped (0.115)          labeled (0.092)
    ============  =====================  =====================  =====================
    3x3x3 2.6 kg  placed at levels 0-4   lost 0-1, placed 2-4   lost 0-2, placed 3-4
    3x3x4 3.5 kg  placed at levels 0-4   lost 0-2, placed 3-4   lost 0-3, placed 4
    ============  =====================  =====================  =====================

    i.e. the paper's order (smooth 3 s, taped/plastic 6 s, labeled 10 s). The force is
    fixed, so lighter boxes hold at faster levels and heavier ones need slower levels or a
    smooth face: six cups on a labeled face lift at most 41.6 N / (g + a), ~4 kg.
    """

    smooth: float = 1.0
    """Category 0, plain cardboard: the vacuum seals (small leaks through board are
    covered by the ejector)."""
    taped: float = 0.115
    """Category 1, tape / plastic film: the film lifts and wrinkles under the lip and
    leaks; the vacuum under the cup collapses to about a tenth."""
    labeled: float = 0.092
    """Category 2, paper label: the label peels from the board under the lip and leaks."""

    def __post_init__(self) -> None:
        for name in ("smooth", "taped", "labeled"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ConfigError(f"seal efficiency {name}={v} outside [0, 1]")

    def efficiency(self, category: int) -> float:
        return (self.smooth, self.taped, self.labeled)[category]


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
        self._box_geoms = {int(physics.bind(b.geom).element_id): b for b in boxes}
        self._cup_ids = np.array([physics.bind(g).element_id for g in self.cup_geoms])
        self._cup_site_ids = np.array([physics.bind(s).element_id for s in self.cup_sites])
        self._act_ids = np.array([physics.bind(a).element_id for a in self.vacuum_actuators])
        self._ctrl_dirty = True

    # ---- contacts -----------------------------------------------------------------
    def cup_contacts(self, physics) -> list[tuple[object, str] | None]:
        """Per cup: (Box, face) it seals on -- touching (within the 4 mm vacuum gap) with its
        centre over the face (LIP_EDGE_TOLERANCE_M) -- or None."""
        out: list[tuple[object, str] | None] = [None] * N_CUPS
        d = physics.data.ptr
        ncon = d.ncon
        if ncon == 0 or not self._box_geoms:
            return out
        con = d.contact
        g1, g2 = con.geom1[:ncon], con.geom2[:ncon]
        for i, cup in enumerate(self._cup_ids):
            for h in np.flatnonzero((g1 == cup) | (g2 == cup)):
                other = int(g2[h] if g1[h] == cup else g1[h])
                box = self._box_geoms.get(other)
                if box is None:
                    continue
                # contact normal points geom1 -> geom2; make it outward from the box face
                n = con.frame[h, :3] if g2[h] == cup else -con.frame[h, :3]
                xmat = d.geom_xmat[other].reshape(3, 3)
                face = face_from_normal(xmat.T @ n)
                centre = xmat.T @ (d.site_xpos[self._cup_site_ids[i]] - d.geom_xpos[other])
                axis = int(np.argmax(np.abs(FACE_NORMALS[face])))
                tang = [a for a in range(3) if a != axis]
                half = box.spec.size_m / 2
                if np.all(np.abs(centre[tang]) <= half[tang] + LIP_EDGE_TOLERANCE_M):
                    out[i] = (box, face)
                    break
        return out

    def cup_contact_mask(self, physics) -> np.ndarray:
        """(6,) bool: cup i seals on a box face."""
        return np.array([c is not None for c in self.cup_contacts(physics)])

    def update_seal(self, physics) -> None:
        """Set each cup's adhesion ctrl from the vacuum command and the touched face."""
        ctrl = physics.data.ptr.ctrl
        if self._vacuum == 0:
            if self._ctrl_dirty:
                ctrl[self._act_ids] = 0.0
                self._ctrl_dirty = False
            return
        for i, hit in enumerate(self.cup_contacts(physics)):
            # a leaking cup (off the face, or on nothing) pulls nothing
            eff = 0.0 if hit is None else self.seal.efficiency(hit[0].spec.category(hit[1]))
            ctrl[self._act_ids[i]] = self._vacuum * eff
        self._ctrl_dirty = True

    def adhesion_forces(self, physics) -> np.ndarray:
        """(6,) adhesion force (N) each cup actuator applies this step."""
        return np.array(physics.bind(self.vacuum_actuators).force, float)


def tool_transform() -> np.ndarray:
    """Flange -> suction_site transform (4x4) for numpy kinematics."""
    t = np.eye(4)
    t[2, 3] = TOOL_LENGTH_M
    return t

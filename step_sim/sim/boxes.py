"""Carton boxes for packing items: size, mass, per-face surface categories and face frames.

Item frame (docs/design.md): l along local x, w along local y, h along local z; the top face
is +z, front -y, back +y, left -x, right +x. On the conveyor the box is yawed so that its
front face (-y) looks toward the robot base.

Each box is one free body with ONE box geom (so contacts are cheap) whose cube texture
shows the surface category per face: plain cardboard (0 smooth), a glossy tape/plastic
strip (1 taped), or a white label with a barcode (2 labeled). Which face a contact
touches is recovered from the contact normal in the box frame (`face_from_normal`).

MuJoCo cannot add bodies at run time, so the task builds the MJCF for a known item list
(the episode's item stream is seeded and drawn up front); unused boxes are parked asleep
in a staging row out of the work area and moved in by the task.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import mujoco
import numpy as np
from dm_control import composer, mjcf

# the density and clearance are defined once in step_sim/cartons.py (the grid's cost table
# classes items by the same mass); re-exported here for the cell's readers
from step_sim.cartons import CARTON_DENSITY as CARTON_DENSITY
from step_sim.cartons import CLEARANCE_M as CLEARANCE_M
from step_sim.cartons import FACES as FACES
from step_sim.cartons import carton_mass, carton_size_m
from step_sim.errors import ConfigError, unknown_name

FACE_NORMALS = {
    "top": np.array([0.0, 0.0, 1.0]),
    "front": np.array([0.0, -1.0, 0.0]),
    "back": np.array([0.0, 1.0, 0.0]),
    "left": np.array([-1.0, 0.0, 0.0]),
    "right": np.array([1.0, 0.0, 0.0]),
    "bottom": np.array([0.0, 0.0, -1.0]),
}
"""Outward face normals in the item frame."""

BOX_FRICTION = 0.5
"""Corrugated board on board/steel, static mu ~0.4-0.6 (packaging handbooks); 0.5 used."""

CATEGORY_COLOURS = {
    0: (0.72, 0.56, 0.36, 1.0),
    1: (0.85, 0.75, 0.55, 0.75),
    2: (0.97, 0.97, 0.95, 1.0),
}
"""Decal colours: cardboard brown (smooth), glossy translucent tape/plastic, white label."""


@dataclass(frozen=True)
class BoxSpec:
    """Physical description of one packing item."""

    item_id: int
    """Item id from the packing stream."""
    dims: tuple[int, int, int]
    """(l, w, h) in grid cells."""
    surfaces: dict[str, int] = field(default_factory=lambda: dict.fromkeys(FACES, 0))
    """Face name -> surface category (0 smooth, 1 taped/plastic, 2 labeled)."""
    cell_m: float = 0.08
    """Grid cell edge (m)."""

    def __post_init__(self) -> None:
        if len(self.dims) != 3 or any(int(d) < 1 for d in self.dims):
            raise ConfigError(f"box dims must be three positive cell counts, got {self.dims}")
        for face, cat in self.surfaces.items():
            if face not in FACES:
                raise unknown_name("face", face, FACES)
            if cat not in (0, 1, 2):
                raise ConfigError(f"surface category of {face!r} must be 0, 1 or 2, got {cat}")

    @property
    def size_m(self) -> np.ndarray:
        """Edge lengths (l, w, h) in metres, clearance included."""
        return carton_size_m(self.dims, self.cell_m)

    @property
    def mass(self) -> float:
        """Mass (kg) from CARTON_DENSITY (step_sim.cartons.carton_mass)."""
        return carton_mass(self.dims, self.cell_m)

    def category(self, face: str) -> int:
        """Surface category of a face (the bottom counts as smooth cardboard)."""
        if face == "bottom":
            return 0
        if face not in FACES:
            raise unknown_name("face", face, FACES)
        return int(self.surfaces.get(face, 0))

    @classmethod
    def from_item(cls, item: object, cell_m: float = 0.08) -> BoxSpec:
        """Build from a packing-core ``Item`` (duck-typed: ``id``, ``dims``, ``surfaces``)."""
        return cls(int(item.id), tuple(int(d) for d in item.dims), dict(item.surfaces), cell_m)


def face_from_normal(normal_local: np.ndarray) -> str:
    """Face whose outward normal is closest to a direction given in the box frame."""
    names = list(FACE_NORMALS)
    dots = [float(FACE_NORMALS[n] @ normal_local) for n in names]
    return names[int(np.argmax(dots))]


_TEX = 32
"""Pixels per face of a box skin."""
_CUBE_SIDE = {"top": "F", "bottom": "B", "front": "D", "back": "U", "left": "L", "right": "R"}
"""MuJoCo cube-texture sides in the object frame: R +x, L -x, U +y, D -y, F +z, B -z."""
_GRID = ".U..LFRB.D.."
"""gridsize 3 x 4 layout of the skin image (row-major)."""


def _face_image(category: int) -> np.ndarray:
    """(32, 32, 3) uint8 face: cardboard, with a tape strip (1) or a label (2)."""
    board = np.array(CATEGORY_COLOURS[0][:3]) * 255
    img = np.tile(board, (_TEX, _TEX, 1))
    if category == 1:  # glossy tape strip across the middle third
        img[_TEX // 3 : 2 * _TEX // 3, :] = np.array([0.9, 0.82, 0.62]) * 255
        img[_TEX // 3 + 2 : _TEX // 3 + 4, :] = 250  # specular streak
    elif category == 2:  # white label with barcode bars
        lo, hi = _TEX // 5, _TEX - _TEX // 5
        img[lo:hi, lo:hi] = 247
        for c in range(lo + 3, hi - 3, 3):
            img[lo + 4 : lo + 12, c] = 30
    return img.astype(np.uint8)


def skin_sheet(spec: BoxSpec) -> np.ndarray:
    """(96, 128, 3) uint8 cube-texture sheet of the box (``_GRID`` layout): one face image
    per side, by surface category."""
    sheet = np.zeros((3 * _TEX, 4 * _TEX, 3), np.uint8)
    for face, side in _CUBE_SIDE.items():
        r, c = divmod(_GRID.index(side), 4)
        sheet[r * _TEX : (r + 1) * _TEX, c * _TEX : (c + 1) * _TEX] = _face_image(
            spec.category(face)
        )
    return sheet


def skin_png(spec: BoxSpec) -> bytes:
    """PNG of :func:`skin_sheet`."""
    import imageio.v3 as iio  # lazy: only model building needs it

    return iio.imwrite("<bytes>", skin_sheet(spec), extension=".png")


def compiled_skin(spec: BoxSpec) -> np.ndarray:
    """The skin as MuJoCo stores a cube texture compiled from :func:`skin_sheet`: the six
    sides stacked, +x (right), -x, +y, -y, +z, -z, each ``_TEX`` rows (uint8, flat)."""
    face_of = {side: face for face, side in _CUBE_SIDE.items()}
    tiles = [_face_image(spec.category(face_of[side])) for side in "RLUDFB"]
    return np.concatenate(tiles).reshape(-1)


class Box(composer.Entity):
    """A carton with a free joint (added by the arena) and one collision geom whose cube
    texture shows each face's surface category (one geom per box keeps sleeping stacks
    cheap; per-face decal geoms cost ~15 % of a step even asleep, measured)."""

    def _build(self, spec: BoxSpec, name: str | None = None) -> None:
        self.spec = spec
        self._mjcf_root = mjcf.RootElement(model=name or f"box{spec.item_id}")
        self.skin = tex = self._mjcf_root.asset.add(
            "texture",
            name="skin",
            type="cube",
            file=mjcf.Asset(skin_png(spec), ".png"),
            gridsize=(3, 4),
            gridlayout=_GRID,
        )
        mat = self._mjcf_root.asset.add("material", name="skin", texture=tex, specular=0.3)
        self.geom = self._mjcf_root.worldbody.add(
            "geom",
            name="collision",
            type="box",
            size=spec.size_m / 2,
            mass=spec.mass,
            friction=(BOX_FRICTION, 0.005, 0.0001),
            material=mat,
            contype=1,
            conaffinity=1,
            group=0,
        )
        self.center_site = self._mjcf_root.worldbody.add(
            "site", name="center", size=[0.005], group=5
        )

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    def resurface(self, physics, surfaces: dict[str, int]) -> None:
        """Give the box other surface categories in its compiled cell: its spec and the
        skin's pixels (a live render context gets them uploaded). Size and mass stay:
        the surface is not in the physics, the gripper's seal model reads it
        (``PackingTask.resurface``). The calibration reuses one compiled cell per box
        size for the three surface categories this way."""
        spec = replace(self.spec, surfaces=dict(surfaces))
        tex = int(physics.bind(self.skin).element_id)
        m = physics.model.ptr
        adr, n = (
            int(m.tex_adr[tex]),
            int(m.tex_width[tex] * m.tex_height[tex] * m.tex_nchannel[tex]),
        )
        pixels = compiled_skin(spec)
        if pixels.size != n:
            raise ConfigError(f"box {spec.item_id}: its skin holds {n} bytes, not {pixels.size}")
        m.tex_data[adr : adr + n] = pixels
        self.spec = spec
        contexts = getattr(physics, "_contexts", None)  # dm_control's render contexts, if made
        if contexts is not None:
            mujoco.mjr_uploadTexture(m, contexts.mujoco.ptr, tex)

    def face_pose(self, physics, face: str) -> tuple[np.ndarray, np.ndarray]:
        """World position of the face centre and its outward unit normal."""
        if face not in FACE_NORMALS:
            raise unknown_name("face", face, FACE_NORMALS)
        pos, quat = self.get_pose(physics)
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, np.asarray(quat, float))
        rot = rot.reshape(3, 3)
        n_local = FACE_NORMALS[face]
        centre = np.asarray(pos) + rot @ (n_local * self.spec.size_m / 2)
        return centre, rot @ n_local

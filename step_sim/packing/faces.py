"""The five graspable faces and how each maps an item's dims to its placed size.

Item frame on the conveyor (docs/design.md): l along x, w along y, h along z, top face up.
Faces by outward normal: top +z, front -y, back +y, left -x, right +x. The grasped face
becomes the top in the bin, so the placed size (sx, sy, sz) is

    top (l, w, h)   front/back (l, h, w)   left/right (w, h, l)

and the 90-degree in-plane rotation swaps sx and sy.
"""

from __future__ import annotations

# the list itself is shared with the physics cell (step_sim/cartons.py): action order of the
# faces inside one buffer slot, action = slot * 5 + FACES.index(face)
from step_sim.cartons import FACES as FACES
from step_sim.errors import unknown_name

N_FACES = len(FACES)

# face -> permutation of (l, w, h) giving the unrotated placed size
FACE_AXES: dict[str, tuple[int, int, int]] = {
    "top": (0, 1, 2),
    "front": (0, 2, 1),
    "back": (0, 2, 1),
    "left": (1, 2, 0),
    "right": (1, 2, 0),
}

# The three faces with distinct placed sizes; back/right duplicate front/left.
PRINCIPAL_FACES: tuple[str, ...] = ("top", "front", "left")


def face_index(face: str) -> int:
    """Index of ``face`` in :data:`FACES`; unknown names list the valid ones."""
    try:
        return FACES.index(face)
    except ValueError:
        raise unknown_name("face", face, FACES) from None


def placed_size(
    dims: tuple[int, int, int], face: str, rotated: bool = False
) -> tuple[int, int, int]:
    """Size (sx, sy, sz) in the bin of an item with ``dims`` grasped by ``face``."""
    if face not in FACE_AXES:
        raise unknown_name("face", face, FACES)
    a, b, c = FACE_AXES[face]
    sx, sy, sz = int(dims[a]), int(dims[b]), int(dims[c])
    return (sy, sx, sz) if rotated else (sx, sy, sz)

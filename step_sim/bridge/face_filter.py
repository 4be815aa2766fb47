"""The item-faces the physics cell can carry, for the grid to plan with.

The executor refuses an item-face before anything moves when no cup placement that fits
the face holds the box at the slowest speed (``control/grip_check.py``: the cups on the
face at the seal its surface gives, ``MIN_CARRY_FACTOR``). That refusal depends on the
box's size, mass and surfaces only, so the grid can know it up front: the physics
episode's env masks those item-faces (``EnvConfig.face_filter``) and plans only what the
cell can do, as an integrator's pattern planner knows its gripper. Without the mask the
grid chose such faces and the cell refused them (round-15 store: 86 refusals of this
kind in 30 episodes; the check agrees with the executor on 85 of them and on all 586
executed actions; ``tests/bridge/test_face_filter.py`` compares the two on boxes on the
belt), and the physics face mix fell 16 points below the grid's own.

The grid-only episode of a physics spec (``Episode.play_grid``) uses the same filter, so
grid and physics are compared on the same problem.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from step_sim.cartons import CELL_M, carton_mass, carton_size_m


@dataclass
class CellGripFilter:
    """:class:`~step_sim.packing.env_types.FaceFilter` of the suction cell: the faces by
    which some grasp candidate holds the box (cached per dims and surfaces)."""

    cell_m: float = CELL_M
    """Grid cell edge (m): box size and mass as the cell builds them (``step_sim.cartons``)."""
    name: str = "cell-grip"
    """Recorded in the episode record's ``env.face_filter``."""
    _cache: dict = field(default_factory=dict, repr=False)

    def allowed(self, item) -> frozenset[str]:
        from step_sim.control.grip_check import carriable_faces
        from step_sim.sim.boxes import FACES
        from step_sim.sim.gripper import SealModel

        key = (tuple(int(d) for d in item.dims), tuple(sorted(item.surfaces.items())))
        if key not in self._cache:
            seal = SealModel()  # the cell's seal model (sim.load builds it with the default)
            eff = {f: seal.efficiency(int(item.surfaces[f])) for f in FACES}
            he = carton_size_m(key[0], self.cell_m) / 2
            self._cache[key] = carriable_faces(he, carton_mass(key[0], self.cell_m), eff, FACES)
        return self._cache[key]

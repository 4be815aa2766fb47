"""The join of the grid packing core and the physics cell.

* :mod:`~step_sim.bridge.pose`: grid placement <-> box pose in the cell (and the grid
  cells a box that physics left elsewhere occupies);
* :mod:`~step_sim.bridge.setup`: the box list the cell is built with (from the
  episode's own item stream; the cell never draws boxes itself) and the speed level
  each action starts at;
* :mod:`~step_sim.bridge.closed_loop`: one episode in closed loop, from an
  :class:`~step_sim.episodes.EpisodeSpec`, returning its record;
* :mod:`~step_sim.bridge.play`: many episodes on a backend (this process, a pool, Ray),
  records in order;
* :mod:`~step_sim.bridge.metrics`: episode metrics and the ``evaluate --sim`` row,
  counted by the typed outcome;
* :mod:`~step_sim.bridge.video`: the captioned mp4.

The join neither prints nor writes files; the commands do.
"""

from step_sim.bridge.pose import (
    empty_heightmap,
    in_bin,
    obstacle_cells,
    place_target,
    placement_target,
)
from step_sim.bridge.setup import start_levels

__all__ = [
    "empty_heightmap",
    "in_bin",
    "obstacle_cells",
    "place_target",
    "placement_target",
    "start_levels",
]

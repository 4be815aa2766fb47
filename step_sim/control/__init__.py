"""step_sim.control: motion execution on the simulated cell (mink IK, timed trajectories,
suction-failure detection, retries, measured times) and the cost-table writer.

Public API (numpy + mink; MuJoCo models come from ``step_sim.sim``)::

    time_parametrize, JointTrajectory, IRB2600_VMAX, IRB2600_AMAX   # trajectory.py
    SpeedLevel, SPEED_LADDER, speed_level, slower                   # speed.py
    IKSolver, IKResult                                              # ik.py
    MeasuredAction, GraspMonitor, FailureThresholds                 # measure.py
    Outcome                                                         # outcome.py
    Executor, ExecutorConfig, PlaceTarget, target_rotation          # executor.py
    PhysicsCell, task_cell                                          # physics_cell.py
    build_table, write_table                                        # cost_table.py
"""

from __future__ import annotations

from step_sim.control.cost_table import build_table, write_table
from step_sim.control.executor import Executor, ExecutorConfig, PlaceTarget, target_rotation
from step_sim.control.ik import IKResult, IKSolver
from step_sim.control.measure import FailureThresholds, GraspMonitor, MeasuredAction
from step_sim.control.outcome import Outcome
from step_sim.control.physics_cell import PhysicsCell, task_cell
from step_sim.control.speed import SPEED_LADDER, SpeedLevel, slower, speed_level
from step_sim.control.trajectory import (
    IRB2600_AMAX,
    IRB2600_VMAX,
    JointTrajectory,
    time_parametrize,
)

__all__ = [
    "IRB2600_AMAX",
    "IRB2600_VMAX",
    "SPEED_LADDER",
    "Executor",
    "ExecutorConfig",
    "FailureThresholds",
    "GraspMonitor",
    "IKResult",
    "IKSolver",
    "JointTrajectory",
    "MeasuredAction",
    "Outcome",
    "PhysicsCell",
    "PlaceTarget",
    "SpeedLevel",
    "build_table",
    "slower",
    "speed_level",
    "target_rotation",
    "task_cell",
    "time_parametrize",
    "write_table",
]

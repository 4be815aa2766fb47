"""step_sim.sim: the MuJoCo packing cell (IRB 2600, six-cup suction, conveyor, bin).

Entry point: ``load(name, seed, items=None, ...)`` -> dm_control composer Environment with
``env.task`` a :class:`PackingTask`. Rendering lives in ``step_sim.sim.render`` and is
imported lazily (no EGL needed to simulate).
"""

from __future__ import annotations

import ctypes.util
import os

# Headless by default: dm_control picks its GL backend when first imported. Only ask for
# EGL where libEGL exists; otherwise dm_control falls back to whatever works (or to no
# renderer), so simulation never needs GL.
if "MUJOCO_GL" not in os.environ and ctypes.util.find_library("EGL"):
    os.environ["MUJOCO_GL"] = "egl"

from step_sim.sim.arm import Arm  # noqa: E402
from step_sim.sim.bin import Bin  # noqa: E402
from step_sim.sim.boxes import FACES, Box, BoxSpec, face_from_normal  # noqa: E402
from step_sim.sim.conveyor import BOX_QUAT, Conveyor  # noqa: E402
from step_sim.sim.gripper import SealModel, SuctionGripper, tool_transform  # noqa: E402
from step_sim.sim.layout import DEFAULT_LAYOUT, CellLayout  # noqa: E402
from step_sim.sim.registry import TASKS, load, registered  # noqa: E402
from step_sim.sim.task import PackingTask  # noqa: E402

__all__ = [
    "Arm",
    "Bin",
    "Box",
    "BoxSpec",
    "BOX_QUAT",
    "CellLayout",
    "Conveyor",
    "DEFAULT_LAYOUT",
    "FACES",
    "PackingTask",
    "SealModel",
    "SuctionGripper",
    "TASKS",
    "face_from_normal",
    "load",
    "registered",
    "tool_transform",
]

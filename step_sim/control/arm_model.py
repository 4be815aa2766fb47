"""The kinematic model the IK works on: the IRB 2600 with the suction gripper attached.

Compiled from the cell's own asset files (``assets/irb2600``, ``assets/suction_gripper``)
with :class:`mujoco.MjSpec`, so the IK sees exactly the link chain and suction site of
the simulated robot, but none of the boxes' free joints (nv stays 6, the QP stays small).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import mujoco
import numpy as np

from step_sim.errors import ModelError

ASSETS = Path(__file__).resolve().parents[2] / "assets"
ARM_XML = ASSETS / "irb2600" / "irb2600.xml"
GRIPPER_XML = ASSETS / "suction_gripper" / "suction_gripper.xml"
ARM_JOINTS = tuple(f"joint{i}_joint" for i in range(1, 7))
GRIPPER_PREFIX = "gripper/"
SUCTION_SITE = GRIPPER_PREFIX + "suction_site"


@lru_cache(maxsize=2)
def _compile(arm_xml: str, gripper_xml: str) -> mujoco.MjModel:
    for f in (arm_xml, gripper_xml):
        if not Path(f).is_file():
            raise ModelError(f"model file missing: {f}")
    arm = mujoco.MjSpec.from_file(arm_xml)
    arm.attach(
        mujoco.MjSpec.from_file(gripper_xml),
        site=arm.site("attachment_site"),
        prefix=GRIPPER_PREFIX,
    )
    return arm.compile()


def ik_arm_model(arm_xml: Path = ARM_XML, gripper_xml: Path = GRIPPER_XML) -> mujoco.MjModel:
    """Arm + gripper model (6 joints, ``gripper/suction_site``); cached per file pair."""
    return _compile(str(arm_xml), str(gripper_xml))


def home_q(model: mujoco.MjModel) -> np.ndarray:
    """The arm's ``home`` keyframe configuration."""
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    if key < 0:
        raise ModelError("arm model has no 'home' keyframe")
    return model.key_qpos[key][:6].copy()

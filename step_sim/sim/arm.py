"""The ABB IRB 2600 arm as a composer entity (MJCF in assets/irb2600/irb2600.xml)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from dm_control import composer, mjcf

from step_sim.sim import kinematics as kin

ASSETS = Path(__file__).resolve().parents[2] / "assets"
ARM_XML = ASSETS / "irb2600" / "irb2600.xml"


class Arm(composer.Entity):
    """Six position-servoed joints, an ``attachment_site`` at the flange, a home pose.

    Command joints with ``physics.bind(arm.actuators).ctrl = q`` (position targets, rad);
    the servos track time-parametrized references (see tests/sim/test_arm.py for the
    measured tracking error).
    """

    def _build(self, name: str = "irb2600") -> None:
        self._mjcf_root = mjcf.from_path(str(ARM_XML))
        self._mjcf_root.model = name
        self.joints = [self._mjcf_root.find("joint", n) for n in kin.JOINT_NAMES]
        self.actuators = [self._mjcf_root.find("actuator", f"joint{i}") for i in range(1, 7)]
        self.velocity_actuators = [
            self._mjcf_root.find("actuator", f"joint{i}_vel") for i in range(1, 7)
        ]
        self.flange_site = self._mjcf_root.find("site", "attachment_site")
        home = self._mjcf_root.find("key", "home")
        self.home_qpos = np.array(home.qpos, float)
        # keyframes of attached entities would mis-size once the gripper adds actuators
        home.remove()
        self.velocity_limits = np.array(
            self._mjcf_root.find("numeric", "irb2600_velocity_limits").data, float
        )
        self.joint_ranges = np.array([j.range for j in self.joints], float)

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @property
    def attachment_site(self) -> mjcf.Element:
        return self.flange_site

    def set_joints(self, physics, qpos: np.ndarray, ctrl: bool = True) -> None:
        """Teleport the joints (zero velocity) and, by default, hold them there."""
        physics.bind(self.joints).qpos = qpos
        physics.bind(self.joints).qvel = 0.0
        if ctrl:
            physics.bind(self.actuators).ctrl = qpos
            physics.bind(self.velocity_actuators).ctrl = 0.0

    def joint_positions(self, physics) -> np.ndarray:
        return np.array(physics.bind(self.joints).qpos, float)

    def joint_velocities(self, physics) -> np.ndarray:
        return np.array(physics.bind(self.joints).qvel, float)
